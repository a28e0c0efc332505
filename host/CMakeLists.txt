# The default scene is data, kept as JSON in the tree and embedded so the binary runs anywhere.
set(HG_DEFAULT_SCENE ${CMAKE_CURRENT_SOURCE_DIR}/synth/default_scene.json)
set(HG_DEFAULT_SCENE_CPP ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp)
add_custom_command(OUTPUT ${HG_DEFAULT_SCENE_CPP}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${HG_DEFAULT_SCENE} -DOUTPUT=${HG_DEFAULT_SCENE_CPP}
    -DSYMBOL=hg_default_scene_json -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${HG_DEFAULT_SCENE} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake)

# Libraries by concern, so that each links only what it needs (the README's layout section draws
# the graph). The server links neither OpenCV nor Embree: it takes cameras already parsed and a
# static occlusion octree built beforehand.

# The workcell as data: meshes (OBJ/STL), the robot, the static occlusion octree (queries, files).
add_library(hg_workcell STATIC
  io/mesh_io.cpp
  occlusion/static_occlusion.cpp
  robot/robot.cpp)
target_link_libraries(hg_workcell PUBLIC hg_engine)

# The server: the octree stage, views of its tree, and Server::step (one frame graph a frame).
add_library(hg_server STATIC
  reconstruct/octree_update.cpp
  reconstruct/octree_view.cpp
  server/server.cpp)
target_link_libraries(hg_server PUBLIC hg_workcell hg_kernels hg_engine)

# Distance queries between the robot, the octree and the static B-Reps, the speed heuristic and
# certified path segments (paper 000 section 2.3): what planners read the reconstruction through.
add_library(hg_distance STATIC
  distance/brep_hierarchy.cpp
  distance/distance_batch.cpp
  distance/distance_geometry.cpp
  distance/distance_kernel_scene.cpp
  distance/distance_query.cpp
  distance/octree_obstacles.cpp
  distance/path_certification.cpp
  distance/robot_hierarchy.cpp)
find_package(Threads REQUIRED)
target_link_libraries(hg_distance PUBLIC hg_server hg_workcell Threads::Threads)

# FCL as the distance queries' peer (the CLI's and the benchmarks' comparison) and the collision
# checker of the planning baseline a MoveIt user would run.
find_package(fcl REQUIRED)
add_library(hg_distance_fcl STATIC distance/fcl_peer.cpp)
target_link_libraries(hg_distance_fcl PUBLIC hg_distance fcl octomap)

# The camera node: segmentation and the silhouette's pyramid, one frame graph a frame.
add_library(hg_camera_node STATIC segment/camera_node.cpp)
target_link_libraries(hg_camera_node PUBLIC hg_kernels hg_engine)

# Exports of a reconstruction: OctoMap .bt, PLY, projections for previews.
add_library(hg_export STATIC
  reconstruct/octomap_export.cpp
  reconstruct/octree_export.cpp)
target_link_libraries(hg_export PUBLIC hg_server octomap)

# Ground truth and scoring: the people's capsule geometry, the octree against it.
add_library(hg_evaluation STATIC
  reconstruct/frame_work.cpp
  reconstruct/miss_analysis.cpp
  reconstruct/octree_accuracy.cpp
  synth/capsule.cpp)
target_link_libraries(hg_evaluation PUBLIC hg_server nlohmann_json::nlohmann_json OpenCV::core OpenCV::imgproc)

# Files people already have: PNG, OpenCV calibration YAML, video and image sequences, datasets.
add_library(hg_io STATIC
  dataset/dataset.cpp
  io/camera_yaml.cpp
  io/contact_sheet.cpp
  io/json_file.cpp
  io/png.cpp
  io/time_plot.cpp)
target_link_libraries(hg_io PUBLIC hg_workcell nlohmann_json::nlohmann_json PNG::PNG
  OpenCV::core OpenCV::imgproc OpenCV::imgcodecs OpenCV::videoio)

# Offline and cross-check tools on the host: Embree ray casting of robot masks and of the static
# obstacles (the static occlusion octree's builder), and the occlusion stage on its own.
add_library(hg_occlusion_tools STATIC
  common/embree_util.cpp
  occlusion/embree_occlusion.cpp
  occlusion/occlusion_pipeline.cpp
  occlusion/static_occlusion_build.cpp)
target_link_libraries(hg_occlusion_tools PUBLIC hg_workcell hg_kernels embree)

# The synthetic workcell: scene description, people, Embree renderer, dataset writer.
add_library(hg_synth STATIC
  synth/dataset_scene.cpp
  synth/depth_sensor_model.cpp
  synth/people.cpp
  synth/renderer.cpp
  synth/scene.cpp
  synth/synth_writer.cpp
  synth/textures.cpp
  ${HG_DEFAULT_SCENE_CPP})
target_link_libraries(hg_synth PUBLIC hg_evaluation hg_io hg_occlusion_tools embree)

# Offline B-Rep capture (paper 000 section 2.1): the depth sensor's noise and tracking error, sweep
# and TUM RGB-D readers, per-frame plane extraction, fusion into the global model, alignment to
# the cell, export, and the score against the scene's ground truth. Boost.Geometry (headers only)
# does the polygons' union, buffer and intersection.
find_package(Boost REQUIRED)
add_library(hg_capture STATIC
  capture/brep_alignment.cpp
  capture/brep_capture.cpp
  capture/brep_preview.cpp
  capture/brep_export.cpp
  capture/brep_fusion.cpp
  capture/brep_score.cpp
  capture/captured_brep.cpp
  capture/plane_geometry.cpp
  capture/plane_extraction.cpp
  capture/sweep_reader.cpp)
target_link_libraries(hg_capture PUBLIC hg_synth hg_distance hg_io Boost::headers OpenCV::core OpenCV::imgproc OpenCV::imgcodecs)
# GCC flags Boost.Geometry's own rescale policy as maybe-uninitialized once inlined into our code.
target_compile_options(hg_capture PUBLIC $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
# Boost 1.74's math constants include a header it has since deprecated: no note in every build.
target_compile_definitions(hg_capture PUBLIC BOOST_ALLOW_DEPRECATED_HEADERS)

# Segmentation scored against ground truth beside OpenCV's subtractors.
add_library(hg_segment_eval STATIC segment/segment_eval.cpp)
target_link_libraries(hg_segment_eval PUBLIC hg_camera_node OpenCV::core OpenCV::imgproc OpenCV::video OpenCV::bgsegm)

# Path planning (paper 000 section 2.3): the blackboard, its agents (OMPL's PRM and RRT-Connect,
# our spline agent), path annotation and choice, the execution agent and the simulated controller.
# Only libompl itself: the package's OMPL_LIBRARIES also names Boost's development libraries,
# which libompl already links at run time.
find_package(ompl REQUIRED)
find_library(HG_OMPL_LIBRARY NAMES ompl PATHS ${OMPL_LIBRARY_DIRS} REQUIRED)
add_library(hg_planning STATIC
  planning/blackboard.cpp
  planning/direct_agent.cpp
  planning/execution_agent.cpp
  planning/ompl_agents.cpp
  planning/path_annotation.cpp
  planning/path_timing.cpp
  planning/planning_world.cpp
  planning/robot_controller.cpp
  planning/separation.cpp
  planning/spline_agent.cpp)
target_include_directories(hg_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(hg_planning PUBLIC hg_distance PRIVATE hg_distance_fcl ${HG_OMPL_LIBRARY})

# The whole system in a closed loop: renderer -> perception -> planning -> controller -> renderer,
# judged against the scene's ground truth.
add_library(hg_loop STATIC
  loop/closed_loop.cpp
  loop/ground_truth_separation.cpp)
target_link_libraries(hg_loop PUBLIC hg_planning hg_synth hg_camera_node hg_server hg_occlusion_tools)

# Camera nodes on their own machines (paper 000 section 2.2.1): the wire format, the node's
# endpoint and the server's puller on ZeroMQ, zstd and LZ4; a dataset camera as a node runs it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HG_NET_DEPS REQUIRED IMPORTED_TARGET GLOBAL libzmq libzstd liblz4)
add_library(hg_net STATIC
  net/camera_endpoint.cpp
  net/camera_puller.cpp
  net/camera_wire.cpp
  net/joint_state_feed.cpp
  net/replay_camera.cpp)
target_link_libraries(hg_net PUBLIC hg_camera_node hg_occlusion_tools hg_synth hg_kernels hg_engine PRIVATE PkgConfig::HG_NET_DEPS Threads::Threads)

# The backend conformance harness.
# Shared, so that every family's self-registering cases are linked (a static archive would drop
# the object files nothing refers to).
add_library(hg_conformance SHARED
  conformance/conformance.cpp
  conformance/distance_cases.cpp
  conformance/distance_scenes.cpp
  conformance/fault_injection.cpp
  conformance/octree_cases.cpp
  conformance/quadtree_cases.cpp
  conformance/raster_cases.cpp
  conformance/raster_scenes.cpp
  conformance/segment_cases.cpp
  conformance/util_cases.cpp)
target_link_libraries(hg_conformance PUBLIC hg_camera_node hg_distance hg_backends hg_workcell hg_kernels)

# What the CLI shares between commands: argument helpers, progress bars, previews.
add_library(hg_cli_support STATIC
  cli/cli_common.cpp
  cli/progress.cpp
  cli/quadtree_preview.cpp)
target_link_libraries(hg_cli_support PUBLIC hg_backends hg_io nlohmann_json::nlohmann_json CLI11::CLI11)

# Everything, for the CLI, the tests and the benchmarks.
add_library(hg_host INTERFACE)
target_link_libraries(hg_host INTERFACE hg_server hg_distance hg_distance_fcl hg_camera_node hg_export hg_evaluation hg_io hg_occlusion_tools
  hg_planning hg_loop hg_net hg_capture hg_synth hg_segment_eval hg_conformance hg_cli_support hg_backends)

add_executable(hullgraph cli/main.cpp cli/camera_node_command.cpp cli/capture_command.cpp cli/distance_command.cpp cli/node_processes.cpp cli/remote_cameras.cpp cli/distance_kernel_check.cpp cli/occlusion_command.cpp cli/reconstruct_command.cpp
  cli/run_command.cpp cli/run_media.cpp cli/segment_command.cpp cli/sequence_replay.cpp cli/synth_command.cpp)
add_dependencies(hullgraph hg_backend_modules)
target_link_libraries(hullgraph PRIVATE hg_host CLI11::CLI11)
