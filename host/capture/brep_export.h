#pragma once
// What the capture writes and the online part reads back:
//   - OBJ of the obstacle faces as captured (polygon faces, the best estimate);
//   - scene JSON {"static_obstacles": [...]} of their conservative closure, which is what the
//     static occlusion and the distance queries load (--static-breps). A sweep sees each
//     obstacle only in part (never a table's underside, rarely a board's edge), and a camera
//     may look at an obstacle exactly through a face the sweep missed: the faces alone would
//     let that camera vote free behind a real obstacle. So faces closer than 2 x the error
//     bound + kClusterGap are grouped into obstacles, and each becomes the vertical prism of
//     its convex footprint grown by the bound, from the floor (minus the bound) to its top
//     (plus the bound). That holds the true obstacle whenever its captured faces span its
//     footprint to within the bound and it stands on the floor (the cell's static furniture);
//     the price is that no camera sees under or through it. bench/README.md measures both.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "host/capture/captured_brep.h"
#include "host/io/mesh_io.h"

namespace hg {

void writeBrepObj(const std::string& path, const CapturedBrep& brep);
inline constexpr double kClusterGap = 0.05;  // metres between faces of one obstacle
inline constexpr double kMinSlab = 0.001;     // metres a footprint is grown by at the least
// A group of faces whose footprint exceeds this share of the cell's floor is split into one
// prism per face (brep_export.cpp says why).
inline constexpr double kMaxClusterShare = 0.25;
// The conservative closure as polygon meshes (convex faces), one prism per obstacle.
std::vector<PolygonMesh> conservativeObstacles(const CapturedBrep& brep);
nlohmann::json brepSceneJson(const CapturedBrep& brep);
void writeBrepSceneJson(const std::string& path, const CapturedBrep& brep, const nlohmann::json& extra = {});

// A --static-breps file: scene JSON with "static_obstacles" (what writeBrepSceneJson writes, or
// any scene's obstacles array) or an OBJ of polygon faces. Throws InputError naming the file.
std::vector<PolygonMesh> readStaticBreps(const std::string& path);

}  // namespace hg
