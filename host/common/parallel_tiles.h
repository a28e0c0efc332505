#pragma once
// Image work split into tiles handed out to a few threads through an atomic counter: the
// load balances itself (tiles with many hits take longer) and results do not depend on which
// thread took which tile.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace hg {

// Calls fn(x0, y0, x1, y1, counter) for every tile of the rectangle [rx0, rx1) x [ry0, ry1)
// on up to `threads` threads (the caller's among them); `counter` is a per-thread tally summed
// into *total at the end. Rethrows the first exception a tile threw.
template <class Fn>
void parallelTiles(uint32_t rx0, uint32_t ry0, uint32_t rx1, uint32_t ry1, uint32_t tileW, uint32_t tileH,
                   int threads, std::atomic<uint64_t>* total, Fn&& fn) {
  if (rx1 <= rx0 || ry1 <= ry0) return;
  const uint32_t tx = (rx1 - rx0 + tileW - 1) / tileW, ty = (ry1 - ry0 + tileH - 1) / tileH;
  std::atomic<uint32_t> next{0};
  std::exception_ptr error;
  std::mutex errorMutex;
  auto worker = [&] {
    uint64_t local = 0;
    try {
      for (uint32_t t; (t = next.fetch_add(1)) < tx * ty;) {
        const uint32_t x0 = rx0 + (t % tx) * tileW, y0 = ry0 + (t / tx) * tileH;
        fn(x0, y0, std::min(rx1, x0 + tileW), std::min(ry1, y0 + tileH), local);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(errorMutex);
      if (!error) error = std::current_exception();
      next = tx * ty;
    }
    if (total) *total += local;
  };
  std::vector<std::thread> pool;
  const int n = std::max(1, std::min<int>(threads, int(tx * ty)));
  for (int i = 1; i < n; ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

inline int defaultThreads(int requested) {
  return requested > 0 ? requested : int(std::max(1u, std::thread::hardware_concurrency()));
}

// Calls fn(i) for i in [0, count) on up to `threads` threads (0: one per hardware thread), the
// caller's among them: independent items such as one camera's triangle setup each.
template <class Fn>
void parallelFor(size_t count, int threads, Fn&& fn) {
  parallelTiles(0, 0, uint32_t(count), 1, 1, 1, defaultThreads(threads), nullptr,
                [&](uint32_t x0, uint32_t, uint32_t, uint32_t, uint64_t&) { fn(size_t(x0)); });
}

}  // namespace hg
