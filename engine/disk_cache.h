#pragma once
// On-disk caches of compiled kernels (OpenCL program binaries, the Vulkan pipeline cache).
//
// Every cache file is an entry: a fixed header (magic, format version, payload length, payload
// checksum) and the payload. A driver that is handed a truncated or flipped binary may crash
// inside itself (PoCL does), so nothing reaches a driver before its length and checksum match;
// a bad entry is removed, reported once on stderr and rebuilt by the caller.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hg {

// $HULLGRAPH_CACHE_DIR, else $XDG_CACHE_HOME/hullgraph, else $HOME/.cache/hullgraph, else a
// folder under the system temp dir; `sub` is appended and created.
std::filesystem::path cacheDir(std::string_view sub);

// 64-bit FNV-1a, printed as 16 hex digits; used for cache keys, not for security.
uint64_t fnv1a64(std::string_view data, uint64_t seed = 0xcbf29ce484222325ull);
std::string hex64(uint64_t v);

// Entries are read and written through engine/file_io.h: regular files only (a FIFO would
// block), bounded in size, written whole.
inline constexpr size_t kMaxCacheEntryBytes = size_t(1) << 30;

// The entry format, exposed for the fuzz target and the tests.
inline constexpr size_t kCacheHeaderBytes = 32;
std::vector<unsigned char> sealCacheEntry(std::span<const unsigned char> payload);
// The payload of a well-formed entry; nullopt (and why, when asked) otherwise.
std::optional<std::span<const unsigned char>> openCacheEntry(std::span<const unsigned char> entry,
                                                             std::string* why = nullptr);

// The payload stored at path. Absent: nullopt, silently. Present but not a valid entry: the
// file is removed, one warning names it and the reason, and nullopt tells the caller to rebuild.
std::optional<std::vector<unsigned char>> readCacheEntry(const std::filesystem::path& path);
// Seals and writes atomically; false when the cache folder is not writable (a read-only cache
// only costs time).
bool writeCacheEntry(const std::filesystem::path& path, std::span<const unsigned char> payload);

}  // namespace hg
