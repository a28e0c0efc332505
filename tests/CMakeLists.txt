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
# Backend modules of another build, which createDevice() must refuse with a clear error.
add_library(hg_fixture_stale_module MODULE fixtures/stale_backend.cpp)
add_library(hg_fixture_wrong_abi_module MODULE fixtures/stale_backend.cpp)
target_compile_definitions(hg_fixture_wrong_abi_module PRIVATE HG_FIXTURE_ABI=1)
foreach(kind stale wrong_abi)
  set_target_properties(hg_fixture_${kind}_module PROPERTIES OUTPUT_NAME hg_backend_vulkan
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fixture-modules/${kind})
endforeach()
add_dependencies(test_device hg_fixture_stale_module hg_fixture_wrong_abi_module)
target_compile_definitions(test_device PRIVATE HG_FIXTURE_MODULES="${CMAKE_CURRENT_BINARY_DIR}/fixture-modules")
if(HG_HAVE_VULKAN AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_vulkan_backend.cpp)
  hg_test(test_vulkan_backend unit test_vulkan_backend.cpp)
  target_link_libraries(test_vulkan_backend PRIVATE hg_backend_vulkan Vulkan::Vulkan)
endif()
if(HG_HAVE_OPENCL AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_opencl_backend.cpp)
  hg_test(test_opencl_backend unit test_opencl_backend.cpp)
  target_compile_definitions(test_opencl_backend PRIVATE CL_TARGET_OPENCL_VERSION=120)
  target_link_libraries(test_opencl_backend PRIVATE hg_backend_opencl OpenCL::OpenCL)
endif()
hg_test(test_disk_cache unit test_disk_cache.cpp)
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
# Bad input: exit code 2 and one "hullgraph: error:" line (expect.sh checks both).
set(HG_EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh)
function(hg_cli_error name)
  add_test(NAME ${name} COMMAND ${HG_EXPECT} 2 "hullgraph: error: " -- $<TARGET_FILE:hullgraph> ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "unit;cli" ENVIRONMENT "${HG_TEST_ENV}")
endfunction()
hg_cli_error(cli.bad_subcommand frobnicate)
hg_cli_error(cli.bad_backend quadtree --backend metal --frames 1)
hg_cli_error(cli.bad_option quadtree --width -5)
hg_cli_error(cli.bad_family conformance --kernel nosuch)
hg_cli_error(cli.bad_peer_threshold segment --video /nonexistent.avi --peers mog2-vt0 --out bad-peer)
hg_cli_error(cli.bad_blend_weight segment --video /nonexistent.avi --blend-weight 2 --out bad-blend)
add_test(NAME cli.quadtree_small COMMAND hullgraph quadtree --width 97 --height 61 --frames 3)
add_test(NAME cli.quadtree_preview COMMAND hullgraph quadtree --width 97 --height 61 --frames 2
  --preview ${CMAKE_CURRENT_BINARY_DIR}/preview.png --report ${CMAKE_CURRENT_BINARY_DIR}/quadtree.json)
hg_cli_error(cli.bad_preview_path quadtree --width 9 --height 9 --frames 1
  --preview /nonexistent-dir/preview.png)
# No GPU backend modules (as on a machine without the Vulkan/OpenCL loaders): still runs.
add_test(NAME cli.devices_without_gpu_modules COMMAND ${CMAKE_COMMAND} -E env
  HULLGRAPH_BACKEND_DIR=${CMAKE_CURRENT_BINARY_DIR}/no-modules $<TARGET_FILE:hullgraph> devices)
set_tests_properties(cli.devices_without_gpu_modules PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "cpu +available[^\n]*\nvulkan +unavailable[^\n]*cannot load")
add_test(NAME cli.conformance_detects_fault COMMAND hullgraph conformance --backend cpu --kernel quadtree --inject-fault)
set_tests_properties(cli.help cli.devices cli.quadtree_small cli.quadtree_preview
  PROPERTIES LABELS "unit;cli")
# Exits non-zero, and must say so in its summary rather than crash.
set_tests_properties(cli.conformance_detects_fault PROPERTIES
  PASS_REGULAR_EXPRESSION "conformance: [0-9]+ passed, [1-9][0-9]* failed" LABELS "unit;cli")
set_tests_properties(cli.help cli.devices cli.quadtree_small cli.conformance_detects_fault
  cli.quadtree_preview PROPERTIES ENVIRONMENT "${HG_TEST_ENV}")
hg_test(test_camera unit test_camera.cpp)
target_link_libraries(test_camera PRIVATE hg_host)
target_compile_definitions(test_camera PRIVATE HG_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions")
hg_test(test_dataset unit test_dataset.cpp)
target_link_libraries(test_dataset PRIVATE hg_host)
hg_test(test_synth unit test_synth.cpp)
target_link_libraries(test_synth PRIVATE hg_host)
# The offline B-Rep capture: the sensor model and readers, the per-frame steps, fusion, scoring.
foreach(t test_depth_sensor test_capture test_brep_score)
  hg_test(${t} unit ${t}.cpp)
  target_link_libraries(${t} PRIVATE hg_capture)
endforeach()

# The synthetic workcell end to end: a small dataset, its validation, and each broken variant.
set(HG_SYNTH_DIR ${CMAKE_CURRENT_BINARY_DIR}/synth-small)
add_test(NAME cli.synth_small COMMAND ${HG_EXPECT} 0 "wrote .*Mrays/s" -- $<TARGET_FILE:hullgraph>
  synth --frames 3 --width 64 --height 36 --out ${HG_SYNTH_DIR} --sweep 2
  --preview ${CMAKE_CURRENT_BINARY_DIR}/synth_preview.png --preview-frame 2
  --report ${CMAKE_CURRENT_BINARY_DIR}/synth.json)
set_tests_properties(cli.synth_small PROPERTIES FIXTURES_SETUP synth_small)
add_test(NAME cli.dataset_valid COMMAND ${HG_EXPECT} 0 "valid" -- $<TARGET_FILE:hullgraph>
  dataset ${HG_SYNTH_DIR} --report ${CMAKE_CURRENT_BINARY_DIR}/dataset.json)
add_test(NAME cli.dataset_broken COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/broken_datasets.sh
  $<TARGET_FILE:hullgraph> ${HG_SYNTH_DIR} ${CMAKE_CURRENT_BINARY_DIR}/broken-datasets)
set_tests_properties(cli.dataset_valid cli.dataset_broken PROPERTIES FIXTURES_REQUIRED synth_small)
set_tests_properties(cli.synth_small cli.dataset_valid cli.dataset_broken PROPERTIES
  LABELS "unit;cli" ENVIRONMENT "${HG_TEST_ENV}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/malformed_scene.json "{\"robot\": {\"trajectory\": [ }")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/bad_scene.json "{\"robot\": {\"trajectory\": [{\"t\": 0, \"q_deg\": [0, 0]}]}, \"cameras\": {\"ring\": {}}}")
hg_cli_error(cli.synth_missing_scene synth --scene /nonexistent/scene.json --out ${CMAKE_CURRENT_BINARY_DIR}/x)
hg_cli_error(cli.synth_malformed_scene synth --scene ${CMAKE_CURRENT_BINARY_DIR}/malformed_scene.json --preview x.png)
hg_cli_error(cli.synth_bad_scene synth --scene ${CMAKE_CURRENT_BINARY_DIR}/bad_scene.json --preview x.png)
hg_cli_error(cli.synth_no_output synth --frames 2)
hg_cli_error(cli.synth_width_only synth --width 64 --preview x.png)
hg_cli_error(cli.dataset_missing dataset /nonexistent/dataset)
# The capture's bad input: no source, a missing one, a sweep too short for any face (not an
# error: an empty model), a malformed transform, a TUM folder with a broken ground truth, and
# --static-breps files that are not B-Reps.
hg_cli_error(cli.capture_no_source capture --out ${CMAKE_CURRENT_BINARY_DIR}/x.obj)
hg_cli_error(cli.capture_missing_sweep capture --sweep /nonexistent/sweep --out ${CMAKE_CURRENT_BINARY_DIR}/x.obj)
hg_cli_error(cli.capture_report_over_brep capture --sweep /nonexistent/sweep --out ${CMAKE_CURRENT_BINARY_DIR}/x.obj
  --report ${CMAKE_CURRENT_BINARY_DIR}/x.json)
hg_cli_error(cli.capture_bad_transform capture --sweep ${HG_SYNTH_DIR}/sweep --transform "1 2"
  --out ${CMAKE_CURRENT_BINARY_DIR}/x.obj)
add_test(NAME cli.capture_two_frames COMMAND ${HG_EXPECT} 0 "faces: 0 obstacle" -- $<TARGET_FILE:hullgraph>
  capture --sweep ${HG_SYNTH_DIR}/sweep --out ${CMAKE_CURRENT_BINARY_DIR}/capture-two/b.obj
  --report ${CMAKE_CURRENT_BINARY_DIR}/capture-two/report.json)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tum-broken/depth)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/tum-broken/groundtruth.txt "# timestamp tx ty tz qx qy qz qw\n1.0 0 0 0 0 0 0\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/tum-broken/associations.txt "1.0 rgb/1.0.png 1.0 depth/1.0.png\n")
hg_cli_error(cli.capture_tum_broken capture --tum ${CMAKE_CURRENT_BINARY_DIR}/tum-broken --out ${CMAKE_CURRENT_BINARY_DIR}/x.obj)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/not_breps.json "{\"static_obstacles\": [{\"vertices\": [[0, 0, 0]], \"faces\": [[0, 1, 2]]}]}")
hg_cli_error(cli.reconstruct_bad_static_breps reconstruct --dataset ${HG_SYNTH_DIR} --static-breps ${CMAKE_CURRENT_BINARY_DIR}/not_breps.json
  --out ${CMAKE_CURRENT_BINARY_DIR}/x)
hg_cli_error(cli.static_occlusion_missing_breps static-occlusion --dataset ${HG_SYNTH_DIR} --static-breps /nonexistent/b.json
  --out ${CMAKE_CURRENT_BINARY_DIR}/x.hgso)
set_tests_properties(cli.capture_bad_transform cli.capture_two_frames cli.reconstruct_bad_static_breps
  cli.static_occlusion_missing_breps PROPERTIES FIXTURES_REQUIRED synth_small)
set_tests_properties(cli.capture_two_frames PROPERTIES LABELS "unit;cli" ENVIRONMENT "${HG_TEST_ENV}")
hg_test(test_mesh_io unit test_mesh_io.cpp)
target_link_libraries(test_mesh_io PRIVATE hg_host)
hg_test(test_raster unit test_raster.cpp)
target_link_libraries(test_raster PRIVATE hg_host)

# Robot occlusion masks of the small synthetic dataset on every backend: zero missed robot
# pixels in conservative mode (the command exits 1 otherwise).
foreach(backend cpu vulkan opencl embree)
  add_test(NAME cli.occlusion_${backend} COMMAND ${HG_EXPECT} 0 "all .* 0 " -- $<TARGET_FILE:hullgraph>
    occlusion --dataset ${HG_SYNTH_DIR} --backend ${backend} --out ${CMAKE_CURRENT_BINARY_DIR}/occlusion-${backend}
    --report ${CMAKE_CURRENT_BINARY_DIR}/occlusion-${backend}.json)
  set_tests_properties(cli.occlusion_${backend} PROPERTIES FIXTURES_REQUIRED synth_small
    LABELS "cli" ENVIRONMENT "${HG_TEST_ENV}")
endforeach()
set_tests_properties(cli.occlusion_cpu cli.occlusion_embree PROPERTIES LABELS "unit;cli")
hg_cli_error(cli.occlusion_missing_dataset occlusion --dataset /nonexistent --out ${CMAKE_CURRENT_BINARY_DIR}/x)
hg_cli_error(cli.occlusion_bad_out occlusion --dataset ${HG_SYNTH_DIR} --out /proc/hullgraph-cannot-write)
set_tests_properties(cli.occlusion_bad_out PROPERTIES FIXTURES_REQUIRED synth_small)
hg_cli_error(cli.occlusion_bad_options occlusion --dataset ${HG_SYNTH_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/x
  --coverage centre --dilation 2)
set_tests_properties(cli.occlusion_bad_options PROPERTIES FIXTURES_REQUIRED synth_small)
hg_test(test_static_occlusion unit test_static_occlusion.cpp)
target_link_libraries(test_static_occlusion PRIVATE hg_host)
add_test(NAME cli.static_occlusion COMMAND ${HG_EXPECT} 0 "hidden but clear: 0;" -- $<TARGET_FILE:hullgraph>
  static-occlusion --dataset ${HG_SYNTH_DIR} --depth 6 --samples 5000 --out ${CMAKE_CURRENT_BINARY_DIR}/static.hgso
  --report ${CMAKE_CURRENT_BINARY_DIR}/static.json)
set_tests_properties(cli.static_occlusion PROPERTIES FIXTURES_REQUIRED synth_small LABELS "unit;cli"
  ENVIRONMENT "${HG_TEST_ENV}")
hg_cli_error(cli.static_occlusion_bad_out static-occlusion --dataset ${HG_SYNTH_DIR} --out /nonexistent/dir/x.hgso)
set_tests_properties(cli.static_occlusion_bad_out PROPERTIES FIXTURES_REQUIRED synth_small)
hg_test(test_occlusion_pipeline unit test_occlusion_pipeline.cpp)
target_link_libraries(test_occlusion_pipeline PRIVATE hg_host)
hg_test(test_segment unit test_segment.cpp)
target_link_libraries(test_segment PRIVATE hg_host)

# Segmentation of the small synthetic dataset on every backend, with the peers on the same frames;
# a plain image folder (no calibration); and bad input.
foreach(backend cpu vulkan opencl)
  add_test(NAME cli.segment_${backend} COMMAND ${HG_EXPECT} 0 "hullgraph +[0-9.]+ +[0-9.]+ +[0-9.]+" -- $<TARGET_FILE:hullgraph>
    segment --dataset ${HG_SYNTH_DIR} --backend ${backend} --training 1 --out ${CMAKE_CURRENT_BINARY_DIR}/segment-${backend}
    --report ${CMAKE_CURRENT_BINARY_DIR}/segment-${backend}.json)
  set_tests_properties(cli.segment_${backend} PROPERTIES FIXTURES_REQUIRED synth_small
    LABELS "cli" ENVIRONMENT "${HG_TEST_ENV}")
endforeach()
set_tests_properties(cli.segment_cpu PROPERTIES LABELS "unit;cli")
add_test(NAME cli.segment_peers COMMAND ${HG_EXPECT} 0 "gsoc +[0-9.]+" -- $<TARGET_FILE:hullgraph>
  segment --dataset ${HG_SYNTH_DIR} --camera 1 --peers all --training 1 --out ${CMAKE_CURRENT_BINARY_DIR}/segment-peers)
add_test(NAME cli.segment_images COMMAND ${HG_EXPECT} 0 "no ground truth" -- $<TARGET_FILE:hullgraph>
  segment --images ${HG_SYNTH_DIR}/frames/cam_00 --peers mog2 --out ${CMAKE_CURRENT_BINARY_DIR}/segment-images)
set_tests_properties(cli.segment_peers cli.segment_images PROPERTIES FIXTURES_REQUIRED synth_small
  LABELS "unit;cli" ENVIRONMENT "${HG_TEST_ENV}")
if(EXISTS /usr/share/doc/opencv-doc/examples/data/vtest.avi)
  add_test(NAME cli.segment_vtest COMMAND ${HG_EXPECT} 0 "no ground truth" -- $<TARGET_FILE:hullgraph>
    segment --video /usr/share/doc/opencv-doc/examples/data/vtest.avi --frames 12 --training 4
    --out ${CMAKE_CURRENT_BINARY_DIR}/segment-vtest --report ${CMAKE_CURRENT_BINARY_DIR}/segment-vtest.json)
  set_tests_properties(cli.segment_vtest PROPERTIES LABELS "unit;cli" ENVIRONMENT "${HG_TEST_ENV}")
endif()
hg_cli_error(cli.segment_no_input segment --out ${CMAKE_CURRENT_BINARY_DIR}/x)
hg_cli_error(cli.segment_missing_dataset segment --dataset /nonexistent --out ${CMAKE_CURRENT_BINARY_DIR}/x)
hg_cli_error(cli.segment_missing_video segment --video /nonexistent.avi --out ${CMAKE_CURRENT_BINARY_DIR}/x)
hg_cli_error(cli.segment_not_a_video segment --video ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt --out ${CMAKE_CURRENT_BINARY_DIR}/x)
hg_cli_error(cli.segment_bad_peer segment --images ${CMAKE_CURRENT_SOURCE_DIR} --peers mog3 --out ${CMAKE_CURRENT_BINARY_DIR}/x)
hg_cli_error(cli.segment_empty_folder segment --images ${CMAKE_CURRENT_SOURCE_DIR}/cli --out ${CMAKE_CURRENT_BINARY_DIR}/x)
hg_cli_error(cli.segment_bad_camera segment --dataset ${HG_SYNTH_DIR} --camera 42 --out ${CMAKE_CURRENT_BINARY_DIR}/x)
hg_cli_error(cli.segment_bad_backend segment --dataset ${HG_SYNTH_DIR} --backend metal --out ${CMAKE_CURRENT_BINARY_DIR}/x)
set_tests_properties(cli.segment_bad_camera cli.segment_bad_backend PROPERTIES FIXTURES_REQUIRED synth_small)
# Frames of two sizes in one folder.
add_test(NAME cli.segment_mixed_render COMMAND hullgraph synth --frames 1 --width 97 --height 61
  --out ${CMAKE_CURRENT_BINARY_DIR}/mixed-source)
set_tests_properties(cli.segment_mixed_render PROPERTIES FIXTURES_SETUP mixed_source LABELS "unit;cli")
add_test(NAME cli.segment_mixed_setup COMMAND sh -c "mkdir -p mixed-frames && cp synth-small/frames/cam_00/000000.png mixed-frames/a.png && cp mixed-source/frames/cam_00/000000.png mixed-frames/b.png"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(cli.segment_mixed_setup PROPERTIES FIXTURES_SETUP mixed_frames
  FIXTURES_REQUIRED "synth_small;mixed_source" LABELS "unit;cli")
add_test(NAME cli.segment_mixed_sizes COMMAND ${HG_EXPECT} 2 "is 97x61, the first was 64x36" -- $<TARGET_FILE:hullgraph>
  segment --images ${CMAKE_CURRENT_BINARY_DIR}/mixed-frames --out ${CMAKE_CURRENT_BINARY_DIR}/x)
set_tests_properties(cli.segment_mixed_sizes PROPERTIES FIXTURES_REQUIRED mixed_frames LABELS "unit;cli")
# The server linked against its own library only; its link line must hold neither OpenCV nor
# Embree (a deployed server takes parsed cameras and a static occlusion octree built offline).
hg_test(test_server unit test_server.cpp)
target_link_libraries(test_server PRIVATE hg_server)
add_test(NAME server.link_line COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/links_none_of.sh
  $<TARGET_FILE:test_server> libhg_engine "opencv|embree")
set_tests_properties(server.link_line PROPERTIES LABELS "unit")
hg_test(test_distance_geometry unit test_distance_geometry.cpp)
target_link_libraries(test_distance_geometry PRIVATE hg_distance)
hg_test(test_distance_query unit test_distance_query.cpp)
target_link_libraries(test_distance_query PRIVATE hg_distance hg_conformance)
hg_test(test_distance_kernel unit test_distance_kernel.cpp)
target_link_libraries(test_distance_kernel PRIVATE hg_distance hg_conformance)
hg_test(test_octree_votes unit test_octree_votes.cpp)
target_link_libraries(test_octree_votes PRIVATE hg_server hg_backends)
hg_test(test_transport unit test_transport.cpp)
target_link_libraries(test_transport PRIVATE hg_net PkgConfig::HG_NET_DEPS)
hg_test(test_reconstruct unit test_reconstruct.cpp)
target_link_libraries(test_reconstruct PRIVATE hg_host)

# The server's reconstruction of the small synthetic dataset: with ground-truth silhouettes no
# occupied voxel may come out free (the command exits 1 otherwise); with the camera nodes' own.
add_test(NAME cli.reconstruct_gt COMMAND ${HG_EXPECT} 0 "wrote .*octree.ply" -- $<TARGET_FILE:hullgraph>
  reconstruct --dataset ${HG_SYNTH_DIR} --depth 6 --silhouettes gt --out ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-gt
  --report ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-gt.json)
add_test(NAME cli.reconstruct_segment COMMAND ${HG_EXPECT} 0 "wrote .*octree.ply" -- $<TARGET_FILE:hullgraph>
  reconstruct --dataset ${HG_SYNTH_DIR} --depth 6 --out ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-seg)
# The whole pipeline, octree included, on the GPU backends (with ground-truth silhouettes: the
# safety check runs on their octrees too).
foreach(backend vulkan opencl)
  add_test(NAME cli.reconstruct_${backend} COMMAND ${HG_EXPECT} 0 "wrote .*octree.ply" -- $<TARGET_FILE:hullgraph>
    reconstruct --dataset ${HG_SYNTH_DIR} --depth 6 --silhouettes gt --backend ${backend} --frames 12
    --out ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-${backend})
endforeach()
# The camera nodes as processes on loopback (issue 19): the same octree as in-process, and the
# faults of a cell (a node killed, restarted, stalled) survived without freeing a voxel.
add_test(NAME cli.reconstruct_distributed COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/distributed.sh
  $<TARGET_FILE:hullgraph> ${CMAKE_CURRENT_BINARY_DIR}/distributed)
set_tests_properties(cli.reconstruct_distributed PROPERTIES LABELS "cli" ENVIRONMENT "${HG_TEST_ENV}")
hg_cli_error(cli.reconstruct_live_in_process reconstruct --dataset ${HG_SYNTH_DIR} --live --out ${CMAKE_CURRENT_BINARY_DIR}/x)
hg_cli_error(cli.server_bad_rig server --rig ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt --dataset ${HG_SYNTH_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/x)
hg_cli_error(cli.camera_node_bad_endpoint camera-node --camera 0 --dataset ${HG_SYNTH_DIR} --listen nonsense)
hg_cli_error(cli.camera_node_missing_video camera-node --camera 0 --dataset ${HG_SYNTH_DIR} --video /nonexistent.avi)
set_tests_properties(cli.reconstruct_live_in_process cli.server_bad_rig cli.camera_node_bad_endpoint cli.camera_node_missing_video
  PROPERTIES FIXTURES_REQUIRED synth_small)
add_test(NAME cli.server_restart COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/server_restart.sh
  $<TARGET_FILE:hullgraph> ${CMAKE_CURRENT_BINARY_DIR}/server-restart)
set_tests_properties(cli.server_restart PROPERTIES LABELS "cli" ENVIRONMENT "${HG_TEST_ENV}" TIMEOUT 180)
# Safety with the camera nodes' own silhouettes: the whole default sequence at 240x136, through
# segmentation, abstention and two free votes, frees no ground-truth occupied voxel on any frame
# after start-up (the paper's rule, --free-votes 1 --no-abstain, frees up to 20 litres a frame).
set(HG_SAFETY_DIR ${CMAKE_CURRENT_BINARY_DIR}/synth-safety)
add_test(NAME cli.synth_safety COMMAND ${HG_EXPECT} 0 "wrote .*Mrays/s" -- $<TARGET_FILE:hullgraph>
  synth --width 240 --height 136 --out ${HG_SAFETY_DIR} --sweep 120)
add_test(NAME cli.reconstruct_safety COMMAND ${HG_EXPECT} 0 "frames with a false negative: 0 of 76" --
  $<TARGET_FILE:hullgraph> reconstruct --dataset ${HG_SAFETY_DIR} --depth 8 --fail-on-false-negative
  --out ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-safety --report ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-safety.json)
set_tests_properties(cli.synth_safety PROPERTIES FIXTURES_SETUP synth_safety LABELS "cli;safety")
set_tests_properties(cli.reconstruct_safety PROPERTIES FIXTURES_REQUIRED synth_safety LABELS "cli;safety")
# The offline capture on the same cell (issue 20): the default sweep (120 frames, 640x480, sensor
# noise and tracking drift) captured into B-Reps that find every required face; their
# conservative closure leaves no point the true obstacles hide from a camera unmarked, and the
# reconstruction on them frees no ground-truth occupied voxel with ground-truth silhouettes.
set(HG_CAPTURED ${CMAKE_CURRENT_BINARY_DIR}/capture-safety/captured)
add_test(NAME cli.capture_default_cell COMMAND ${HG_EXPECT} 0 "Required faces found: 8 / 8" -- $<TARGET_FILE:hullgraph>
  capture --sweep ${HG_SAFETY_DIR}/sweep --out ${HG_CAPTURED}.obj --preview ${HG_CAPTURED}.png
  --report ${HG_CAPTURED}-report.json)
add_test(NAME cli.static_occlusion_captured COMMAND ${HG_EXPECT} 0 "hidden but clear: 0;" -- $<TARGET_FILE:hullgraph>
  static-occlusion --dataset ${HG_SAFETY_DIR} --static-breps ${HG_CAPTURED}.json --depth 8
  --out ${HG_CAPTURED}.hgso --report ${HG_CAPTURED}-static.json)
add_test(NAME cli.reconstruct_captured COMMAND ${HG_EXPECT} 0 "frames with a false negative: 0 of 76" --
  $<TARGET_FILE:hullgraph> reconstruct --dataset ${HG_SAFETY_DIR} --silhouettes gt --static-breps ${HG_CAPTURED}.json
  --depth 8 --fail-on-false-negative --out ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-captured
  --report ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-captured.json)
set_tests_properties(cli.capture_default_cell PROPERTIES FIXTURES_REQUIRED synth_safety FIXTURES_SETUP captured_breps
  LABELS "cli;safety")
set_tests_properties(cli.static_occlusion_captured cli.reconstruct_captured PROPERTIES
  FIXTURES_REQUIRED "synth_safety;captured_breps" LABELS "cli;safety")
# The camouflage scene (bench/scenes/camouflage.json: shirt in the wall's colour, trousers in the
# doorway's darkness) at 240x136: no voxel of the worker comes out free on any frame either.
set(HG_CAMOUFLAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/synth-camouflage)
add_test(NAME cli.synth_camouflage COMMAND ${HG_EXPECT} 0 "wrote .*Mrays/s" -- $<TARGET_FILE:hullgraph>
  synth --scene ${PROJECT_SOURCE_DIR}/bench/scenes/camouflage.json --width 240 --height 136 --out ${HG_CAMOUFLAGE_DIR})
add_test(NAME cli.reconstruct_camouflage COMMAND ${HG_EXPECT} 0 "frames with a false negative: 0 of 76" --
  $<TARGET_FILE:hullgraph> reconstruct --dataset ${HG_CAMOUFLAGE_DIR} --depth 8 --fail-on-false-negative
  --out ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-camouflage --report ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-camouflage.json)
set_tests_properties(cli.synth_camouflage PROPERTIES FIXTURES_SETUP synth_camouflage LABELS "cli;safety")
set_tests_properties(cli.reconstruct_camouflage PROPERTIES FIXTURES_REQUIRED synth_camouflage LABELS "cli;safety")
# The node budget (kernels/octree/octree.h): every frame of the camouflage scene stops refining
# where 60000 checks run out, and still no voxel of the worker comes out free.
add_test(NAME cli.reconstruct_node_budget COMMAND ${HG_EXPECT} 0
  "frames left coarse by the node budget \\(60000\\): [1-9][0-9]* of " --
  $<TARGET_FILE:hullgraph> reconstruct --dataset ${HG_CAMOUFLAGE_DIR} --depth 8 --node-budget 60000 --fail-on-false-negative
  --out ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-budget --report ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-budget.json)
set_tests_properties(cli.reconstruct_node_budget PROPERTIES FIXTURES_REQUIRED synth_camouflage LABELS "cli;safety")
# Distance queries on a snapshot (host/distance): the hierarchical queries agree with brute
# force over all leaf pairs and the octree's distance never exceeds the people's true distance
# (the command exits 1 otherwise); at depth 8 through the camera nodes' own silhouettes, and on
# the tiny dataset with ground truth; a frame past the end is bad input.
add_test(NAME cli.distance_segment COMMAND ${HG_EXPECT} 0
  "against brute force \\(12 poses\\): largest difference [-+.e0-9]+ m, hierarchical above brute force: 0" --
  $<TARGET_FILE:hullgraph> distance --dataset ${HG_SAFETY_DIR} --frame 79 --depth 8 --poses 200 --brute 12 --fcl 0
  --report ${CMAKE_CURRENT_BINARY_DIR}/distance-segment.json --preview ${CMAKE_CURRENT_BINARY_DIR}/distance-segment.png)
set_tests_properties(cli.distance_segment PROPERTIES FIXTURES_REQUIRED synth_safety LABELS "cli;safety")
add_test(NAME cli.distance_gt COMMAND ${HG_EXPECT} 0 "FCL \\(20 poses, [0-9]+ voxels built" --
  $<TARGET_FILE:hullgraph> distance --dataset ${HG_SYNTH_DIR} --frame 2 --depth 6 --silhouettes gt --poses 500 --brute 100 --fcl 20
  --report ${CMAKE_CURRENT_BINARY_DIR}/distance-gt.json)
# The batched kernel family on both GPU backends through the command: never above the host's query.
foreach(backend vulkan opencl)
  add_test(NAME cli.distance_kernel_${backend} COMMAND ${HG_EXPECT} 0
    "batched kernel on ${backend} .*: 103 poses, .* above it on 0; 0 cut short, 0 with loops ended" --
    $<TARGET_FILE:hullgraph> distance --dataset ${HG_SYNTH_DIR} --frame 2 --depth 6 --silhouettes gt --poses 100 --brute 0
    --fcl 0 --backend ${backend})
  set_tests_properties(cli.distance_kernel_${backend} PROPERTIES FIXTURES_REQUIRED synth_small LABELS "cli"
    ENVIRONMENT "${HG_TEST_ENV}")
endforeach()
add_test(NAME cli.distance_bad_frame COMMAND ${HG_EXPECT} 2 "is past the dataset's last" --
  $<TARGET_FILE:hullgraph> distance --dataset ${HG_SYNTH_DIR} --frame 3 --silhouettes gt)
set_tests_properties(cli.distance_gt cli.distance_bad_frame PROPERTIES FIXTURES_REQUIRED synth_small LABELS "cli"
  ENVIRONMENT "${HG_TEST_ENV}")
# A peer's masks through the same server and scoring (the trade-off table's MOG2 rows), and an
# unknown peer refused before any work.
add_test(NAME cli.reconstruct_peer_silhouettes COMMAND ${HG_EXPECT} 0 "silhouettes' person pixels: precision 0\\.[0-9]+, recall 0\\.[0-9]+" --
  $<TARGET_FILE:hullgraph> reconstruct --dataset ${HG_CAMOUFLAGE_DIR} --depth 6 --silhouettes mog2
  --out ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-peer --report ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-peer.json)
set_tests_properties(cli.reconstruct_peer_silhouettes PROPERTIES FIXTURES_REQUIRED synth_camouflage LABELS "cli")
add_test(NAME cli.reconstruct_bad_peer COMMAND ${HG_EXPECT} 2 "unknown peer 'bogus'" --
  $<TARGET_FILE:hullgraph> reconstruct --dataset /nonexistent --silhouettes bogus)
set_tests_properties(cli.reconstruct_bad_peer PROPERTIES LABELS "unit;cli" ENVIRONMENT "${HG_TEST_ENV}")
# The same with the moving-texture options (bench/README.md, "Dynamic backgrounds"): four
# patterns, blends and the own-output weight gate must not free a voxel of the worker either.
add_test(NAME cli.reconstruct_camouflage_textures COMMAND ${HG_EXPECT} 0 "frames with a false negative: 0 of 76" --
  $<TARGET_FILE:hullgraph> reconstruct --dataset ${HG_CAMOUFLAGE_DIR} --depth 8 --fail-on-false-negative
  --patterns 4 --blend-weight 0.125 --weight-gate-own
  --out ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-camouflage-textures
  --report ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-camouflage-textures.json)
set_tests_properties(cli.reconstruct_camouflage_textures PROPERTIES FIXTURES_REQUIRED synth_camouflage
  LABELS "cli;safety")
set_tests_properties(cli.reconstruct_gt cli.reconstruct_segment cli.reconstruct_vulkan cli.reconstruct_opencl
  PROPERTIES FIXTURES_REQUIRED synth_small LABELS "unit;cli" ENVIRONMENT "${HG_TEST_ENV}")
set_tests_properties(cli.reconstruct_gt PROPERTIES FIXTURES_SETUP reconstruct_bt)
# OctoMap's own tools read the .bt.
find_program(HG_BT2VRML bt2vrml)
if(HG_BT2VRML)
  add_test(NAME cli.reconstruct_bt_reads COMMAND ${HG_BT2VRML} ${CMAKE_CURRENT_BINARY_DIR}/reconstruct-gt/octree.bt)
  set_tests_properties(cli.reconstruct_bt_reads PROPERTIES FIXTURES_REQUIRED reconstruct_bt LABELS "unit;cli"
    FAIL_REGULAR_EXPRESSION "rror|annot")
endif()
hg_cli_error(cli.reconstruct_missing_dataset reconstruct --dataset /nonexistent --out ${CMAKE_CURRENT_BINARY_DIR}/x)
hg_cli_error(cli.reconstruct_bad_depth reconstruct --dataset /nonexistent --depth 13 --out ${CMAKE_CURRENT_BINARY_DIR}/x)
hg_cli_error(cli.reconstruct_bad_preview reconstruct --dataset ${HG_SYNTH_DIR} --preview-frame 99 --out ${CMAKE_CURRENT_BINARY_DIR}/x)
hg_cli_error(cli.reconstruct_bad_silhouettes reconstruct --dataset ${HG_SYNTH_DIR} --silhouettes magic --out ${CMAKE_CURRENT_BINARY_DIR}/x)
set_tests_properties(cli.reconstruct_bad_preview cli.reconstruct_bad_silhouettes PROPERTIES FIXTURES_REQUIRED synth_small)

# Issue 14's hostile-input round: one test per defect found, each with the repro that failed.
foreach(case corrupt_kernel_cache far_camera nested_yaml concurrent_out full_disk_rerun huge_cell
    write_errors duplicate_camera_name size_guards exit_codes synth_stale_files dataset_contents
    one_line_stderr small_cli)
  add_test(NAME cli.hostile.${case} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/hostile_inputs.sh
    $<TARGET_FILE:hullgraph> ${HG_SYNTH_DIR} ${CMAKE_CURRENT_BINARY_DIR}/hostile ${case})
  set_tests_properties(cli.hostile.${case} PROPERTIES FIXTURES_REQUIRED synth_small
    LABELS "unit;cli;hostile" ENVIRONMENT "${HG_TEST_ENV}")
endforeach()
# These probe the GPU backends (PoCL, lavapipe), which the sanitizer run leaves out.
set_tests_properties(cli.hostile.corrupt_kernel_cache cli.hostile.one_line_stderr cli.hostile.write_errors
  PROPERTIES LABELS "cli;hostile")

# The blackboard, its agents, annotation, timing and the controller (issue 18).
hg_test(test_planning unit test_planning.cpp)
target_link_libraries(test_planning PRIVATE hg_planning hg_conformance)
# The whole system in the loop, deterministic mode (issue 18). Labelled "loop", not "unit": under
# the sanitizers it takes six minutes, and test_planning and cli.run_small keep the same code
# under them.
hg_test(test_closed_loop loop test_closed_loop.cpp)
target_link_libraries(test_closed_loop PRIVATE hg_loop hg_backends)
add_test(NAME cli.run_small COMMAND hullgraph run --frames 6 --width 160 --height 90 --iterations 20 --quiet
  --out run-small --report run-small/report.json)
set_tests_properties(cli.run_small PROPERTIES LABELS "unit;cli" ENVIRONMENT "${HG_TEST_ENV}")
hg_cli_error(cli.run_bad_planner run --planners prm,astar --frames 2)
hg_cli_error(cli.run_missing_scene run --scene /nonexistent/scene.json --frames 2)
