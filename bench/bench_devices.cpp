#include "bench/bench_devices.h"

#include <map>
#include <memory>
#include <string>

namespace hg::bench {

Device* deviceOrSkip(BackendKind kind, benchmark::State& state) {
  struct Slot {
    std::unique_ptr<Device> dev;
    std::string why;
    bool tried = false;
  };
  static std::map<BackendKind, Slot> slots;
  Slot& s = slots[kind];
  if (!s.tried) {
    s.tried = true;
    try {
      s.dev = createDevice(kind);
    } catch (const std::exception& e) {
      s.why = e.what();
    }
  }
  if (!s.dev) state.SkipWithError(("backend unavailable: " + s.why).c_str());
  return s.dev.get();
}

}  // namespace hg::bench
