#pragma once
// The camera-to-server wire format (paper 000 section 2.2.1: each camera PC keeps its latest
// silhouette and occlusion state, the server pulls them at the start of a reconstruction frame).
// The format is this comment, field by field; everything little endian.
//
// Pull request, server -> node, one frame of HG_PULL_BYTES:
//   "HGPQ" | u16 version | u16 flags (bit 0: lockstep) | u64 request id | u64 wanted sequence
//   (the node's frame number; 0 with bit 0 clear: the latest) | u32 wait ms (how long the node
//   may hold the request for the wanted frame) | u32 0 | f64 the server's frame time (s)
// Reply, node -> server, two frames:
//   1: "HGPR" | u16 version | u16 status (0 frame, 1 no frame yet, 2 the wanted frame is gone)
//      | u64 the request id it answers
//   2 (status 0): the camera message below, as the node encoded it once for every pull.
// Camera message:
//   "HGCM" | u16 version | u16 camera | u64 calibration id | u64 sequence | f64 capture time (s)
//   | u32 width | u32 height | u16 joints | u8 codec | u8 flags (bit 0: abstention present)
//   | u32 silhouette raw bytes | u32 silhouette packed bytes | u32 abstention raw | u32 packed
//   | f64 joints[joints] (the robot's pose the occlusion mask belongs to)
//   | packed silhouette | packed abstention
// A pyramid travels as its states in the quadtree family's compact encoding (encodeQuadtree,
// change flags cleared), then the codec. Change flags are the receiver's to make against what it
// last used (QuadtreePyramid::rebaseChanges), so a missed pull never loses a change.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/camera.h"
#include "kernels/quadtree/quadtree.h"

namespace hg {

inline constexpr uint16_t kWireVersion = 1;
inline constexpr size_t kPullBytes = 40;
inline constexpr size_t kReplyHeaderBytes = 16;
// The largest message the server accepts: two 8192x8192 pyramids' states uncompressed, with room.
inline constexpr size_t kMaxCameraMessageBytes = size_t(48) << 20;

enum class WireCodec : uint8_t { None = 0, Zstd = 1, Lz4 = 2 };
const char* wireCodecName(WireCodec c);
// Throws InputError for an unknown name (none, zstd, lz4).
WireCodec parseWireCodec(const std::string& name);

// What the node's message says, with its pyramids decoded (change flags all clear).
struct CameraMessage {
  uint16_t camera = 0;
  uint64_t calibration = 0;
  uint64_t sequence = 0;
  double captureTime = 0;
  std::vector<double> q;
  QuadtreePyramid silhouette;
  std::optional<QuadtreePyramid> abstain;
};

struct EncodedSizes {
  size_t silhouetteRaw = 0, silhouettePacked = 0, abstainRaw = 0, abstainPacked = 0, total = 0;
};

// The message's bytes. The pyramids' change flags are not sent (copies are cleared).
std::vector<uint8_t> encodeCameraMessage(const CameraMessage& m, WireCodec codec, int level = 1,
                                         EncodedSizes* sizes = nullptr);
// Throws InputError naming the problem: bad magic, another version, truncated, oversized, sizes
// that disagree, a codec stream that does not decode to its stated size, a bad pyramid.
CameraMessage decodeCameraMessage(std::span<const uint8_t> bytes);
// The same into `out`, reusing its pyramids' storage (the server decodes every camera's frame
// into the same memory); on an error `out` holds garbage.
void decodeCameraMessage(std::span<const uint8_t> bytes, CameraMessage& out);
// The camera id and sequence alone, for a receiver that must route a message before decoding it
// (nullopt: not a camera message of this version).
struct CameraMessageHeader {
  uint16_t camera = 0;
  uint64_t calibration = 0, sequence = 0;
  double captureTime = 0;
};
std::optional<CameraMessageHeader> peekCameraMessage(std::span<const uint8_t> bytes);
// What a message's parts weigh, from its header alone (nullopt: not a message of this version).
std::optional<EncodedSizes> peekCameraMessageSizes(std::span<const uint8_t> bytes);

struct PullRequest {
  uint64_t id = 0;
  bool lockstep = false;
  uint64_t wanted = 0;   // lockstep: exactly this frame; live: at least this one (0: the latest)
  uint32_t waitMs = 0;   // how long the node may hold the request for the wanted frame
  double frameTime = 0;  // the server's frame time, on the clock the capture times use
};
std::vector<uint8_t> encodePullRequest(const PullRequest& r);
std::optional<PullRequest> decodePullRequest(std::span<const uint8_t> bytes);

enum class ReplyStatus : uint16_t { Frame = 0, NoFrame = 1, Gone = 2 };
struct ReplyHeader {
  ReplyStatus status = ReplyStatus::Frame;
  uint64_t request = 0;
};
std::vector<uint8_t> encodeReplyHeader(const ReplyHeader& h);
std::optional<ReplyHeader> decodeReplyHeader(std::span<const uint8_t> bytes);

// A 64-bit hash of everything that decides where a camera's pixels look (size, intrinsics,
// distortion, pose): the server refuses a node whose id differs from its rig file's camera.
uint64_t calibrationId(const Camera& c);

// The codec alone, for the benchmarks (throws InputError on a stream that does not decode to
// `rawSize` bytes).
std::vector<uint8_t> compressBytes(std::span<const uint8_t> raw, WireCodec codec, int level = 1);
std::vector<uint8_t> decompressBytes(std::span<const uint8_t> packed, size_t rawSize, WireCodec codec);

}  // namespace hg
