find_package(GTest REQUIRED)
include(GoogleTest)

add_library(hg_test_support STATIC test_support.cpp)
target_link_libraries(hg_test_support PUBLIC hg_backends GTest::gtest)
add_dependencies(hg_test_support hg_backend_modules)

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
  target_link_libraries(test_vulkan_backend PRIVATE hg_backend_vulkan Vulkan::Vulkan)
endif()
if(HG_HAVE_OPENCL AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_opencl_backend.cpp)
  hg_test(test_opencl_backend unit test_opencl_backend.cpp)
  target_compile_definitions(test_opencl_backend PRIVATE CL_TARGET_OPENCL_VERSION=120)
  target_link_libraries(test_opencl_backend PRIVATE hg_backend_opencl OpenCL::OpenCL)
endif()
hg_test(test_frame_graph unit test_frame_graph.cpp)
hg_test(test_quadtree unit test_quadtree.cpp)

add_executable(test_conformance test_conformance.cpp)
target_link_libraries(test_conformance PRIVATE hg_test_support hg_host GTest::gtest_main)
gtest_discover_tests(test_conformance
  TEST_FILTER "AllBackends*"
  PROPERTIES LABELS "conformance" ENVIRONMENT "${HG_TEST_ENV}" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_conformance
  TEST_FILTER "ConformanceHarness*"
  PROPERTIES LABELS "unit;conformance" ENVIRONMENT "${HG_TEST_ENV}" DISCOVERY_TIMEOUT 60)

# The CLI's contract: exit codes and one-line errors.
add_test(NAME cli.help COMMAND hullgraph --help)
add_test(NAME cli.devices COMMAND hullgraph devices)
add_test(NAME cli.bad_subcommand COMMAND hullgraph frobnicate)
add_test(NAME cli.bad_backend COMMAND hullgraph quadtree --backend metal --frames 1)
add_test(NAME cli.bad_option COMMAND hullgraph quadtree --width -5)
add_test(NAME cli.bad_family COMMAND hullgraph conformance --kernel nosuch)
add_test(NAME cli.quadtree_small COMMAND hullgraph quadtree --width 97 --height 61 --frames 3)
add_test(NAME cli.quadtree_preview COMMAND hullgraph quadtree --width 97 --height 61 --frames 2
  --preview ${CMAKE_CURRENT_BINARY_DIR}/preview.png --report ${CMAKE_CURRENT_BINARY_DIR}/quadtree.json)
add_test(NAME cli.bad_preview_path COMMAND hullgraph quadtree --width 9 --height 9 --frames 1
  --preview /nonexistent-dir/preview.png)
# No GPU backend modules (as on a machine without the Vulkan/OpenCL loaders): still runs.
add_test(NAME cli.devices_without_gpu_modules COMMAND ${CMAKE_COMMAND} -E env
  HULLGRAPH_BACKEND_DIR=${CMAKE_CURRENT_BINARY_DIR}/no-modules $<TARGET_FILE:hullgraph> devices)
set_tests_properties(cli.devices_without_gpu_modules PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "cpu +available[^\n]*\nvulkan +unavailable[^\n]*cannot load")
add_test(NAME cli.conformance_detects_fault COMMAND hullgraph conformance --backend cpu --kernel quadtree --inject-fault)
set_tests_properties(cli.bad_subcommand cli.bad_backend cli.bad_option cli.bad_family
  cli.bad_preview_path PROPERTIES PASS_REGULAR_EXPRESSION "hullgraph: error: " LABELS "unit;cli")
set_tests_properties(cli.help cli.devices cli.quadtree_small cli.quadtree_preview
  PROPERTIES LABELS "unit;cli")
# Exits non-zero, and must say so in its summary rather than crash.
set_tests_properties(cli.conformance_detects_fault PROPERTIES
  PASS_REGULAR_EXPRESSION "conformance: [0-9]+ passed, [1-9][0-9]* failed" LABELS "unit;cli")
set_tests_properties(cli.help cli.devices cli.bad_subcommand cli.bad_backend cli.bad_option
  cli.bad_family cli.quadtree_small cli.conformance_detects_fault cli.quadtree_preview
  cli.bad_preview_path PROPERTIES ENVIRONMENT "${HG_TEST_ENV}")
