find_package(benchmark REQUIRED)
add_executable(hullgraph_bench bench_devices.cpp bench_quadtree.cpp bench_dispatch.cpp)
target_link_libraries(hullgraph_bench PRIVATE hg_backends benchmark::benchmark)
