find_package(GTest REQUIRED)
include(GoogleTest)

add_library(hg_test_support STATIC test_support.cpp)
target_link_libraries(hg_test_support PUBLIC hg_backends GTest::gtest)

# Tests run with Vulkan validation on and a cache folder inside the build tree.
set(HG_TEST_ENV
  HULLGRAPH_VK_VALIDATION=1
  HULLGRAPH_CACHE_DIR=${PROJECT_BINARY_DIR}/test-cache)

function(hg_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE hg_test_support GTest::gtest_main)
  gtest_discover_tests(${name}
    PROPERTIES LABELS "${label}" ENVIRONMENT "${HG_TEST_ENV}"
    DISCOVERY_TIMEOUT 60)
endfunction()

hg_test(test_device unit test_device.cpp)
if(HG_HAVE_VULKAN AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_vulkan_backend.cpp)
  hg_test(test_vulkan_backend unit test_vulkan_backend.cpp)
  target_link_libraries(test_vulkan_backend PRIVATE Vulkan::Vulkan)
endif()
if(HG_HAVE_OPENCL AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_opencl_backend.cpp)
  hg_test(test_opencl_backend unit test_opencl_backend.cpp)
  target_compile_definitions(test_opencl_backend PRIVATE CL_TARGET_OPENCL_VERSION=120)
  target_link_libraries(test_opencl_backend PRIVATE OpenCL::OpenCL)
endif()
hg_test(test_frame_graph unit test_frame_graph.cpp)
hg_test(test_quadtree unit test_quadtree.cpp)
