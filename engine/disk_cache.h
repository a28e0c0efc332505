#pragma once
// On-disk caches of compiled kernels (OpenCL program binaries, the Vulkan pipeline cache).
#include <cstdint>
#include <filesystem>
#include <optional>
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

std::optional<std::vector<unsigned char>> readFileBytes(const std::filesystem::path& path);
// Writes to a temporary name and renames, so a concurrent reader never sees half a file.
// Returns false (and leaves no file) when the cache folder is not writable.
bool writeFileAtomically(const std::filesystem::path& path, const void* data, size_t bytes);

}  // namespace hg
