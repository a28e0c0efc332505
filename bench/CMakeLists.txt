find_package(benchmark REQUIRED)
add_executable(hullgraph_bench bench_devices.cpp bench_distance.cpp bench_quadtree.cpp bench_dispatch.cpp bench_raster.cpp bench_reconstruct.cpp bench_capture.cpp bench_segmentation.cpp bench_synth.cpp bench_transport.cpp)
target_link_libraries(hullgraph_bench PRIVATE hg_host OpenCV::video OpenCV::bgsegm OpenCV::rgbd benchmark::benchmark)
add_dependencies(hullgraph_bench hg_backend_modules)

# PCL's organised plane segmentation beside the capture's per-frame extraction: a peer a user of
# this field would pick, but Debian's libpcl-dev brings 314 packages (VTK, Qt), so it is opt-in
# (scripts/install-peers.sh, then -DHG_WITH_PCL=ON) and the test build never needs it.
option(HG_WITH_PCL "Build PCL's OrganizedMultiPlaneSegmentation into the capture benchmark" OFF)
# PCL's own CMake package drags in VTK's (which wants MPI's): the three libraries are found
# directly instead.
if(HG_WITH_PCL)
  find_path(HG_PCL_INCLUDE pcl/segmentation/organized_multi_plane_segmentation.h PATH_SUFFIXES pcl-1.13 pcl-1.12 pcl-1.11 REQUIRED)
  foreach(lib common features segmentation search kdtree)
    find_library(HG_PCL_${lib} pcl_${lib} REQUIRED)
    target_link_libraries(hullgraph_bench PRIVATE ${HG_PCL_${lib}})
  endforeach()
  target_compile_definitions(hullgraph_bench PRIVATE HG_HAVE_PCL=1)
  target_include_directories(hullgraph_bench SYSTEM PRIVATE ${HG_PCL_INCLUDE})
endif()
