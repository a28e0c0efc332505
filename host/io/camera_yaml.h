#pragma once
// Camera calibration files in OpenCV FileStorage YAML, the format cv::calibrateCamera users
// already have, so a real rig's calibration drops in unchanged.
//
// Keys read: image_width, image_height, camera_matrix (3x3), distortion_coefficients (4 or 5
// elements, or OpenCV's 8/12/14 when the extra ones are zero), optional camera_name (default:
// the file stem) and optional world->camera extrinsics: rotation_matrix or R (3x3) or rvec
// (Rodrigues, 3 elements), with translation_vector or T or tvec (3 elements). Without
// extrinsics the camera sits at the world origin and hasExtrinsics is false. Other keys are
// ignored.
#include <string>
#include <string_view>

#include "engine/camera.h"

namespace hg {

// A calibration is a few hundred bytes; this bounds what reaches OpenCV's parser.
inline constexpr size_t kMaxCameraYamlBytes = size_t(1) << 20;
// OpenCV's YAML parser recurses once per nested flow collection ('[' or '{') and overflows the
// stack at some tens of thousands; a calibration nests two deep.
inline constexpr int kMaxCameraYamlNesting = 32;

// Throws InputError "<path>: <problem>" for a missing, malformed or implausible file.
Camera readCameraYaml(const std::string& path);
// The same from the file's text; path names it in errors.
Camera parseCameraYaml(std::string_view text, const std::string& path);
// The same checks with OpenCV's parser in this process and no time limit: the fuzz target's
// entry, since coverage in a child process does not reach the fuzzer.
Camera parseCameraYamlInProcess(std::string_view text, const std::string& path);

// Writes every key above (extrinsics only when cam.hasExtrinsics) with 17 significant digits,
// so that readCameraYaml gives back the same doubles. Throws InputError when it cannot write.
void writeCameraYaml(const std::string& path, const Camera& cam);

}  // namespace hg
