find_package(benchmark REQUIRED)
add_executable(hullgraph_bench bench_devices.cpp bench_distance.cpp bench_quadtree.cpp bench_dispatch.cpp bench_raster.cpp bench_reconstruct.cpp bench_capture.cpp bench_segmentation.cpp bench_synth.cpp bench_transport.cpp)
target_link_libraries(hullgraph_bench PRIVATE hg_host OpenCV::video OpenCV::bgsegm OpenCV::rgbd benchmark::benchmark)
add_dependencies(hullgraph_bench hg_backend_modules)
