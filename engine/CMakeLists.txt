add_library(hg_engine SHARED
  camera.cpp
  device.cpp
  disk_cache.cpp
  file_io.cpp
  quiet_stderr.cpp
  frame_graph.cpp
  kernel_registry.cpp)
target_include_directories(hg_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hg_engine PUBLIC Threads::Threads Eigen3::Eigen)
