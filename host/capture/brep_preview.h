#pragma once
// A picture of a captured B-Rep for a person: the cell from above and from the front (-y),
// faces filled by role (obstacles orange, floor grey, walls blue, robot purple), the ground
// truth's outlines in white where the scene is known.
#include <string>
#include <vector>

#include "engine/geometry.h"
#include "host/capture/brep_score.h"
#include "host/capture/captured_brep.h"

namespace hg {

// Throws InputError when the PNG cannot be written.
void writeBrepPreview(const std::string& path, const CapturedBrep& brep, const Box3& cell,
                      const std::vector<GroundTruthFace>* truth = nullptr, int panelSize = 640);

}  // namespace hg
