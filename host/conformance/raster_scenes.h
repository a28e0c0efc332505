#pragma once
// Triangle scenes the raster family is checked on (conformance and unit tests): random
// triangles in front of and behind the camera, the robot arm in a rig camera, edge cases with
// vertices on pixel centres and pixel corners, and the empty scene.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "engine/camera.h"

namespace hg {

struct RasterScene {
  Camera camera;
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;
};

enum class RasterScenePattern { Random, Robot, PixelGrid, FullScreen, Empty };
const char* rasterScenePatternName(RasterScenePattern p);

// A camera at the origin looking along +z (so a point (u, v) px at depth z sits at
// ((u - cx) z / f, (v - cy) z / f, z)), with the scene for that image size.
RasterScene makeRasterScene(RasterScenePattern pattern, uint32_t width, uint32_t height, uint32_t seed);

// The world point at pixel position (u, v), OpenCV convention, at depth z in `camera`.
Eigen::Vector3f pointAtPixel(const Camera& camera, double u, double v, double z);

}  // namespace hg
