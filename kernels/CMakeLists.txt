hg_kernel_family(NAME util GLSL_KERNELS empty iota add groups_for OPENCL)
hg_kernel_family(NAME quadtree GLSL_KERNELS base reduce OPENCL)
hg_kernel_family(NAME raster GLSL_KERNELS triangles OPENCL)
hg_kernel_family(NAME segment GLSL_KERNELS bnn spatial abstain gain compensate event OPENCL)
hg_kernel_family(NAME octree GLSL_KERNELS check scan emit robot OPENCL)
hg_kernel_family(NAME distance GLSL_KERNELS poses OPENCL)

get_property(blobs GLOBAL PROPERTY HG_KERNEL_BLOBS)
add_custom_target(hg_kernel_blobs DEPENDS ${blobs})

add_library(hg_kernels SHARED
  kernels.cpp
  util/util_ref.cpp
  quadtree/quadtree_ref.cpp
  quadtree/quadtree_layout.cpp
  quadtree/quadtree_pyramid.cpp
  quadtree/quadtree_codec.cpp
  quadtree/quadtree_passes.cpp
  raster/raster_ref.cpp
  raster/raster_setup.cpp
  segment/segment_ref.cpp
  segment/segment_fast.cpp
  segment/segment_passes.cpp
  octree/octree_ref.cpp
  octree/octree_fast.cpp
  octree/octree_passes.cpp
  distance/distance_ref.cpp
  distance/distance_passes.cpp)
add_dependencies(hg_kernels hg_kernel_blobs)
target_include_directories(hg_kernels
  PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/kernels
  PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_compile_definitions(hg_kernels PRIVATE HG_HAVE_SPIRV=${HG_HAVE_SPIRV})
target_link_libraries(hg_kernels PUBLIC hg_engine)
# The octree's float projection must round identically on every backend: no fused multiply-adds.
target_compile_options(hg_kernels PRIVATE -ffp-contract=off)
