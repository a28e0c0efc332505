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
