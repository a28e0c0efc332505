add_library(hg_host STATIC
  conformance/conformance.cpp
  conformance/fault_injection.cpp
  cli/progress.cpp
  cli/quadtree_preview.cpp
  io/png.cpp)
target_link_libraries(hg_host PUBLIC hg_backends hg_kernels hg_engine nlohmann_json::nlohmann_json
  PNG::PNG)

add_executable(hullgraph cli/main.cpp)
add_dependencies(hullgraph hg_backend_modules)
target_link_libraries(hullgraph PRIVATE hg_host CLI11::CLI11)
