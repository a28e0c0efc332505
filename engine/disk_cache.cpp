#include "engine/disk_cache.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "engine/error.h"
#include "engine/file_io.h"

namespace hg {

namespace {

constexpr char kMagic[8] = {'H', 'G', 'C', 'A', 'C', 'H', 'E', '\0'};
constexpr uint32_t kFormatVersion = 1;

// Little-endian on every platform we build for; written field by field so the layout is the
// file's, not the compiler's.
void putU32(unsigned char* p, uint32_t v) { std::memcpy(p, &v, 4); }
void putU64(unsigned char* p, uint64_t v) { std::memcpy(p, &v, 8); }
uint32_t getU32(const unsigned char* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
uint64_t getU64(const unsigned char* p) {
  uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

uint64_t checksum(std::span<const unsigned char> bytes) {
  return fnv1a64(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace

std::filesystem::path cacheDir(std::string_view sub) {
  namespace fs = std::filesystem;
  fs::path base;
  if (const char* d = std::getenv("HULLGRAPH_CACHE_DIR"); d && *d) {
    base = d;
  } else if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) {
    base = fs::path(x) / "hullgraph";
  } else if (const char* h = std::getenv("HOME"); h && *h) {
    base = fs::path(h) / ".cache" / "hullgraph";
  } else {
    base = fs::temp_directory_path() / "hullgraph-cache";
  }
  fs::path dir = base / sub;
  std::error_code ec;
  fs::create_directories(dir, ec);
  return dir;
}

uint64_t fnv1a64(std::string_view data, uint64_t seed) {
  uint64_t h = seed;
  for (unsigned char c : data) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string hex64(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::vector<unsigned char> sealCacheEntry(std::span<const unsigned char> payload) {
  std::vector<unsigned char> out(kCacheHeaderBytes + payload.size());
  std::memcpy(out.data(), kMagic, 8);
  putU32(out.data() + 8, kFormatVersion);
  putU32(out.data() + 12, uint32_t(kCacheHeaderBytes));
  putU64(out.data() + 16, payload.size());
  putU64(out.data() + 24, checksum(payload));
  if (!payload.empty()) std::memcpy(out.data() + kCacheHeaderBytes, payload.data(), payload.size());
  return out;
}

std::optional<std::span<const unsigned char>> openCacheEntry(std::span<const unsigned char> entry,
                                                             std::string* why) {
  auto bad = [&](const char* reason) -> std::optional<std::span<const unsigned char>> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (entry.size() < kCacheHeaderBytes) return bad("shorter than its header");
  if (std::memcmp(entry.data(), kMagic, 8) != 0) return bad("not a hullgraph cache entry");
  if (getU32(entry.data() + 8) != kFormatVersion) return bad("written by another format version");
  if (getU32(entry.data() + 12) != kCacheHeaderBytes) return bad("header size does not match");
  const uint64_t length = getU64(entry.data() + 16);
  if (length != entry.size() - kCacheHeaderBytes) return bad("truncated or padded");
  const auto payload = entry.subspan(kCacheHeaderBytes);
  if (checksum(payload) != getU64(entry.data() + 24)) return bad("checksum does not match");
  return payload;
}

std::optional<std::vector<unsigned char>> readCacheEntry(const std::filesystem::path& path) {
  std::error_code ec;
  const auto status = std::filesystem::symlink_status(path, ec);
  if (ec || status.type() == std::filesystem::file_type::not_found) return std::nullopt;
  std::string why = "not a readable regular file";
  std::string bytes;
  bool read = true;
  try {
    bytes = readInputFile(path.string(), kMaxCacheEntryBytes, "kernel cache entry");
  } catch (const InputError&) {
    read = false;
  }
  if (read) {
    const std::span<const unsigned char> entry(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
    if (auto payload = openCacheEntry(entry, &why)) return std::vector<unsigned char>(payload->begin(), payload->end());
  }
  std::filesystem::remove(path, ec);
  std::fprintf(stderr, "hullgraph: warning: dropped kernel cache entry %s (%s%s); rebuilding\n",
               path.c_str(), why.c_str(), ec ? ", and could not remove it" : "");
  return std::nullopt;
}

bool writeCacheEntry(const std::filesystem::path& path, std::span<const unsigned char> payload) {
  const auto entry = sealCacheEntry(payload);
  try {
    writeFileWhole(path.string(), std::string_view(reinterpret_cast<const char*>(entry.data()), entry.size()));
    return true;
  } catch (const InputError&) {
    return false;
  }
}

}  // namespace hg
