# The default scene is data, kept as JSON in the tree and embedded so the binary runs anywhere.
set(HG_DEFAULT_SCENE ${CMAKE_CURRENT_SOURCE_DIR}/synth/default_scene.json)
set(HG_DEFAULT_SCENE_CPP ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp)
add_custom_command(OUTPUT ${HG_DEFAULT_SCENE_CPP}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${HG_DEFAULT_SCENE} -DOUTPUT=${HG_DEFAULT_SCENE_CPP}
    -DSYMBOL=hg_default_scene_json -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${HG_DEFAULT_SCENE} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake)

add_library(hg_host STATIC
  conformance/conformance.cpp
  conformance/fault_injection.cpp
  conformance/raster_cases.cpp
  conformance/raster_scenes.cpp
  conformance/segment_cases.cpp
  conformance/octree_cases.cpp
  cli/progress.cpp
  cli/quadtree_preview.cpp
  cli/cli_common.cpp
  common/embree_util.cpp
  dataset/dataset.cpp
  io/camera_yaml.cpp
  io/contact_sheet.cpp
  occlusion/embree_occlusion.cpp
  occlusion/occlusion_pipeline.cpp
  occlusion/static_occlusion.cpp
  io/mesh_io.cpp
  io/png.cpp
  reconstruct/octomap_export.cpp
  reconstruct/octree_export.cpp
  reconstruct/octree_update.cpp
  robot/robot.cpp
  segment/camera_node.cpp
  segment/segment_eval.cpp
  synth/capsule.cpp
  synth/people.cpp
  synth/renderer.cpp
  synth/scene.cpp
  synth/synth_writer.cpp
  synth/textures.cpp
  ${HG_DEFAULT_SCENE_CPP})
target_link_libraries(hg_host PUBLIC hg_backends hg_kernels hg_engine nlohmann_json::nlohmann_json
  PNG::PNG embree OpenCV::core OpenCV::imgproc OpenCV::imgcodecs OpenCV::videoio OpenCV::video OpenCV::bgsegm octomap)

add_executable(hullgraph cli/main.cpp cli/occlusion_command.cpp cli/reconstruct_command.cpp cli/segment_command.cpp cli/synth_command.cpp)
add_dependencies(hullgraph hg_backend_modules)
target_link_libraries(hullgraph PRIVATE hg_host CLI11::CLI11)
