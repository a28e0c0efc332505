#include "host/net/camera_wire.h"

#include <lz4.h>
#include <zstd.h>

#include <cstring>

#include "engine/disk_cache.h"
#include "engine/error.h"

namespace hg {
namespace {

constexpr char kMessageMagic[4] = {'H', 'G', 'C', 'M'};
constexpr char kPullMagic[4] = {'H', 'G', 'P', 'Q'};
constexpr char kReplyMagic[4] = {'H', 'G', 'P', 'R'};
constexpr size_t kMessageHeader = 4 + 2 + 2 + 8 + 8 + 8 + 4 + 4 + 2 + 1 + 1 + 4 * 4;
constexpr uint16_t kMaxJoints = 64;

class Writer {
 public:
  explicit Writer(std::vector<uint8_t>& out) : out_(out) {}
  void bytes(const void* p, size_t n) {
    if (n == 0) return;
    const size_t at = out_.size();
    out_.resize(at + n);
    std::memcpy(out_.data() + at, p, n);
  }
  template <class T>
  void put(T v) {
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));  // the wire is little endian, as every supported host is
    bytes(b, sizeof(T));
  }

 private:
  std::vector<uint8_t>& out_;
};

class Reader {
 public:
  Reader(std::span<const uint8_t> in, const char* what) : in_(in), what_(what) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, in_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::span<const uint8_t> take(size_t n) {
    need(n);
    auto s = in_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  bool magic(const char (&m)[4]) {
    if (in_.size() < 4 || std::memcmp(in_.data(), m, 4) != 0) return false;
    pos_ = 4;
    return true;
  }
  size_t left() const { return in_.size() - pos_; }

 private:
  void need(size_t n) const {
    if (n > in_.size() - pos_) throw InputError(std::string(what_) + ": truncated");
  }
  std::span<const uint8_t> in_;
  size_t pos_ = 0;
  const char* what_;
};

std::vector<uint8_t> statesOf(const QuadtreePyramid& p) {
  QuadtreePyramid copy = p;
  copy.clearChanges();
  return encodeQuadtree(copy);
}

uint32_t getLE32(const std::vector<uint8_t>& b, size_t at) {
  uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

void pyramidInto(std::span<const uint8_t> packed, size_t raw, WireCodec codec, const char* what, uint32_t width,
                 uint32_t height, QuadtreePyramid& out) {
  const std::vector<uint8_t> states = decompressBytes(packed, raw, codec);
  // The encoding's own size first: a claim of a huge image must not allocate one.
  if (states.size() < 16 || getLE32(states, 8) != width || getLE32(states, 12) != height)
    throw InputError(std::string("camera message: the ") + what + " pyramid's size is not the message's");
  decodeQuadtree(states, out);
  if (out.layout().width() != width || out.layout().height() != height)
    throw InputError(std::string("camera message: the ") + what + " pyramid is " + std::to_string(out.layout().width()) +
                     "x" + std::to_string(out.layout().height()) + ", the message says " + std::to_string(width) + "x" +
                     std::to_string(height));
}

}  // namespace

const char* wireCodecName(WireCodec c) {
  switch (c) {
    case WireCodec::None: return "none";
    case WireCodec::Zstd: return "zstd";
    case WireCodec::Lz4: return "lz4";
  }
  return "?";
}

WireCodec parseWireCodec(const std::string& name) {
  if (name == "none") return WireCodec::None;
  if (name == "zstd") return WireCodec::Zstd;
  if (name == "lz4") return WireCodec::Lz4;
  throw InputError("unknown codec '" + name + "' (none, zstd, lz4)");
}

std::vector<uint8_t> compressBytes(std::span<const uint8_t> raw, WireCodec codec, int level) {
  std::vector<uint8_t> out;
  switch (codec) {
    case WireCodec::None:
      out.assign(raw.begin(), raw.end());
      break;
    case WireCodec::Zstd: {
      out.resize(ZSTD_compressBound(raw.size()));
      const size_t n = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), level);
      if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
      out.resize(n);
      break;
    }
    case WireCodec::Lz4: {
      if (raw.size() > size_t(LZ4_MAX_INPUT_SIZE)) throw InputError("lz4: input too large");
      out.resize(size_t(LZ4_compressBound(int(raw.size()))));
      const int n = LZ4_compress_default(reinterpret_cast<const char*>(raw.data()), reinterpret_cast<char*>(out.data()),
                                         int(raw.size()), int(out.size()));
      if (n <= 0) throw std::runtime_error("lz4: compression failed");
      out.resize(size_t(n));
      break;
    }
  }
  return out;
}

std::vector<uint8_t> decompressBytes(std::span<const uint8_t> packed, size_t rawSize, WireCodec codec) {
  if (rawSize == 0 || rawSize > kMaxCameraMessageBytes)
    throw InputError("camera message: a pyramid of " + std::to_string(rawSize) + " bytes");
  std::vector<uint8_t> out(rawSize);
  switch (codec) {
    case WireCodec::None:
      if (packed.size() != rawSize) throw InputError("camera message: raw pyramid size disagrees");
      std::memcpy(out.data(), packed.data(), rawSize);
      break;
    case WireCodec::Zstd: {
      const size_t n = ZSTD_decompress(out.data(), out.size(), packed.data(), packed.size());
      if (ZSTD_isError(n) || n != rawSize) throw InputError("camera message: the zstd stream does not decode to its stated size");
      break;
    }
    case WireCodec::Lz4: {
      const int n = LZ4_decompress_safe(reinterpret_cast<const char*>(packed.data()), reinterpret_cast<char*>(out.data()),
                                        int(packed.size()), int(out.size()));
      if (n < 0 || size_t(n) != rawSize) throw InputError("camera message: the lz4 stream does not decode to its stated size");
      break;
    }
  }
  return out;
}

std::vector<uint8_t> encodeCameraMessage(const CameraMessage& m, WireCodec codec, int level, EncodedSizes* sizes) {
  if (m.q.size() > kMaxJoints) throw InputError("camera message: more than 64 joints");
  const std::vector<uint8_t> sil = statesOf(m.silhouette);
  const std::vector<uint8_t> silPacked = compressBytes(sil, codec, level);
  std::vector<uint8_t> abs, absPacked;
  if (m.abstain) {
    if (!(m.abstain->layout() == m.silhouette.layout())) throw InputError("camera message: abstention pyramid of another size");
    abs = statesOf(*m.abstain);
    absPacked = compressBytes(abs, codec, level);
  }
  std::vector<uint8_t> out;
  out.reserve(kMessageHeader + 8 * m.q.size() + silPacked.size() + absPacked.size());
  Writer w(out);
  w.bytes(kMessageMagic, 4);
  w.put<uint16_t>(kWireVersion);
  w.put<uint16_t>(m.camera);
  w.put<uint64_t>(m.calibration);
  w.put<uint64_t>(m.sequence);
  w.put<double>(m.captureTime);
  w.put<uint32_t>(m.silhouette.layout().width());
  w.put<uint32_t>(m.silhouette.layout().height());
  w.put<uint16_t>(uint16_t(m.q.size()));
  w.put<uint8_t>(uint8_t(codec));
  w.put<uint8_t>(m.abstain ? 1 : 0);
  w.put<uint32_t>(uint32_t(sil.size()));
  w.put<uint32_t>(uint32_t(silPacked.size()));
  w.put<uint32_t>(uint32_t(abs.size()));
  w.put<uint32_t>(uint32_t(absPacked.size()));
  for (double v : m.q) w.put<double>(v);
  w.bytes(silPacked.data(), silPacked.size());
  w.bytes(absPacked.data(), absPacked.size());
  if (sizes) *sizes = {sil.size(), silPacked.size(), abs.size(), absPacked.size(), out.size()};
  return out;
}

std::optional<CameraMessageHeader> peekCameraMessage(std::span<const uint8_t> bytes) {
  if (bytes.size() < kMessageHeader) return std::nullopt;
  Reader r(bytes, "camera message");
  if (!r.magic(kMessageMagic) || r.get<uint16_t>() != kWireVersion) return std::nullopt;
  CameraMessageHeader h;
  h.camera = r.get<uint16_t>();
  h.calibration = r.get<uint64_t>();
  h.sequence = r.get<uint64_t>();
  h.captureTime = r.get<double>();
  return h;
}

std::optional<EncodedSizes> peekCameraMessageSizes(std::span<const uint8_t> bytes) {
  if (!peekCameraMessage(bytes)) return std::nullopt;
  Reader r(bytes.subspan(44), "camera message");
  EncodedSizes z;
  z.silhouetteRaw = r.get<uint32_t>();
  z.silhouettePacked = r.get<uint32_t>();
  z.abstainRaw = r.get<uint32_t>();
  z.abstainPacked = r.get<uint32_t>();
  z.total = bytes.size();
  return z;
}

CameraMessage decodeCameraMessage(std::span<const uint8_t> bytes) {
  CameraMessage m;
  decodeCameraMessage(bytes, m);
  return m;
}

void decodeCameraMessage(std::span<const uint8_t> bytes, CameraMessage& m) {
  if (bytes.size() > kMaxCameraMessageBytes)
    throw InputError("camera message: " + std::to_string(bytes.size()) + " bytes, more than the " +
                     std::to_string(kMaxCameraMessageBytes) + " accepted");
  Reader r(bytes, "camera message");
  if (!r.magic(kMessageMagic)) throw InputError("camera message: not one (bad magic)");
  const uint16_t version = r.get<uint16_t>();
  if (version != kWireVersion)
    throw InputError("camera message: version " + std::to_string(version) + ", this server speaks " +
                     std::to_string(kWireVersion));
  m.camera = r.get<uint16_t>();
  m.calibration = r.get<uint64_t>();
  m.sequence = r.get<uint64_t>();
  m.captureTime = r.get<double>();
  const uint32_t width = r.get<uint32_t>(), height = r.get<uint32_t>();
  const uint16_t joints = r.get<uint16_t>();
  const uint8_t codecByte = r.get<uint8_t>();
  const uint8_t flags = r.get<uint8_t>();
  const uint32_t silRaw = r.get<uint32_t>(), silPacked = r.get<uint32_t>();
  const uint32_t absRaw = r.get<uint32_t>(), absPacked = r.get<uint32_t>();
  if (codecByte > uint8_t(WireCodec::Lz4)) throw InputError("camera message: unknown codec " + std::to_string(codecByte));
  if (joints > kMaxJoints) throw InputError("camera message: " + std::to_string(joints) + " joints");
  if (flags & ~1u) throw InputError("camera message: unknown flags");
  if (!(flags & 1u) && (absRaw || absPacked)) throw InputError("camera message: abstention bytes without its flag");
  if (width == 0 || height == 0 || width > kMaxImageSide || height > kMaxImageSide)
    throw InputError("camera message: image size " + std::to_string(width) + "x" + std::to_string(height));
  if (!std::isfinite(m.captureTime)) throw InputError("camera message: capture time not finite");
  m.q.resize(joints);
  for (double& v : m.q) {
    v = r.get<double>();
    if (!std::isfinite(v)) throw InputError("camera message: a joint angle is not finite");
  }
  if (size_t(silPacked) + absPacked != r.left())
    throw InputError("camera message: " + std::to_string(r.left()) + " payload bytes, the header says " +
                     std::to_string(size_t(silPacked) + absPacked));
  const WireCodec codec = WireCodec(codecByte);
  pyramidInto(r.take(silPacked), silRaw, codec, "silhouette", width, height, m.silhouette);
  if (flags & 1u) {
    if (!m.abstain) m.abstain.emplace();
    pyramidInto(r.take(absPacked), absRaw, codec, "abstention", width, height, *m.abstain);
  } else {
    m.abstain.reset();
  }
}

std::vector<uint8_t> encodePullRequest(const PullRequest& q) {
  std::vector<uint8_t> out;
  Writer w(out);
  w.bytes(kPullMagic, 4);
  w.put<uint16_t>(kWireVersion);
  w.put<uint16_t>(q.lockstep ? 1 : 0);
  w.put<uint64_t>(q.id);
  w.put<uint64_t>(q.wanted);
  w.put<uint32_t>(q.waitMs);
  w.put<uint32_t>(0);
  w.put<double>(q.frameTime);
  return out;
}

std::optional<PullRequest> decodePullRequest(std::span<const uint8_t> bytes) {
  if (bytes.size() != kPullBytes) return std::nullopt;
  Reader r(bytes, "pull request");
  if (!r.magic(kPullMagic) || r.get<uint16_t>() != kWireVersion) return std::nullopt;
  PullRequest q;
  const uint16_t flags = r.get<uint16_t>();
  if (flags & ~1u) return std::nullopt;
  q.lockstep = flags & 1u;
  q.id = r.get<uint64_t>();
  q.wanted = r.get<uint64_t>();
  q.waitMs = r.get<uint32_t>();
  r.get<uint32_t>();
  q.frameTime = r.get<double>();
  if (!std::isfinite(q.frameTime)) return std::nullopt;
  return q;
}

std::vector<uint8_t> encodeReplyHeader(const ReplyHeader& h) {
  std::vector<uint8_t> out;
  Writer w(out);
  w.bytes(kReplyMagic, 4);
  w.put<uint16_t>(kWireVersion);
  w.put<uint16_t>(uint16_t(h.status));
  w.put<uint64_t>(h.request);
  return out;
}

std::optional<ReplyHeader> decodeReplyHeader(std::span<const uint8_t> bytes) {
  if (bytes.size() != kReplyHeaderBytes) return std::nullopt;
  Reader r(bytes, "reply");
  if (!r.magic(kReplyMagic) || r.get<uint16_t>() != kWireVersion) return std::nullopt;
  const uint16_t status = r.get<uint16_t>();
  if (status > uint16_t(ReplyStatus::Gone)) return std::nullopt;
  return ReplyHeader{ReplyStatus(status), r.get<uint64_t>()};
}

uint64_t calibrationId(const Camera& c) {
  std::string s;
  auto add = [&](const void* p, size_t n) { s.append(static_cast<const char*>(p), n); };
  add(&c.width, 4);
  add(&c.height, 4);
  const double intr[4] = {c.fx, c.fy, c.cx, c.cy};
  add(intr, sizeof intr);
  add(c.dist.data(), sizeof(double) * 5);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double v = c.R(i, j);
      add(&v, 8);
    }
  for (int i = 0; i < 3; ++i) {
    const double v = c.t(i);
    add(&v, 8);
  }
  return fnv1a64(s);
}

}  // namespace hg
