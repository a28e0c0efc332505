#include "host/capture/captured_brep.h"

namespace hg {

const char* faceRoleName(FaceRole r) {
  switch (r) {
    case FaceRole::Obstacle: return "obstacle";
    case FaceRole::Floor: return "floor";
    case FaceRole::Wall: return "wall";
    case FaceRole::Robot: return "robot";
  }
  return "obstacle";
}

}  // namespace hg
