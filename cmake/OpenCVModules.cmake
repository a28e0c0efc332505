# Finds the OpenCV modules hullgraph uses from Debian's per-module -dev packages, which ship
# headers and libraries but no OpenCVConfig.cmake (that comes only with the libopencv-dev
# metapackage and its hundred extra dependencies). Defines OpenCV::<module> imported targets.
find_path(HG_OPENCV_INCLUDE opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module IN LISTS HG_OPENCV_MODULES)
  find_library(HG_OPENCV_${module} opencv_${module} REQUIRED)
  add_library(OpenCV::${module} UNKNOWN IMPORTED)
  set_target_properties(OpenCV::${module} PROPERTIES
    IMPORTED_LOCATION ${HG_OPENCV_${module}}
    INTERFACE_INCLUDE_DIRECTORIES ${HG_OPENCV_INCLUDE})
endforeach()
message(STATUS "OpenCV modules: ${HG_OPENCV_MODULES} (${HG_OPENCV_INCLUDE})")
