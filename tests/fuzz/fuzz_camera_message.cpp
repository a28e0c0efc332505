// What a server decodes from any camera node, and a node from any server (issue 19): the camera
// message with its pyramids and codecs, the pull request, the reply header, the joint state.
#include <cstring>
#include <span>

#include "host/net/camera_wire.h"
#include "host/net/joint_state_feed.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> bytes(data, size);
  hg::fuzz::expectCleanRejection([&] { hg::decodeCameraMessage(bytes); });
  // A bare pyramid encoding, as the message carries it; one that claims an image larger than any
  // camera's is left alone (a legitimate 65536-pixel square would take gigabytes to decode).
  uint32_t w = 0, h = 0;
  if (size >= 16) {
    std::memcpy(&w, data + 8, 4);
    std::memcpy(&h, data + 12, 4);
  }
  if (w <= hg::kMaxImageSide && h <= hg::kMaxImageSide)
    hg::fuzz::expectCleanRejection([&] { hg::decodeQuadtree(bytes); });
  (void)hg::peekCameraMessageSizes(bytes);
  (void)hg::decodePullRequest(bytes);
  (void)hg::decodeReplyHeader(bytes);
  (void)hg::decodeJointSample(data, size);
  return 0;
}
