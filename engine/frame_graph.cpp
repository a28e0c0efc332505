#include "engine/frame_graph.h"

#include <algorithm>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "engine/error.h"

namespace hg {

namespace {

size_t roundUp4(size_t n) { return std::max<size_t>(4, (n + 3) & ~size_t(3)); }

const char* lifetimeName(ResourceLifetime l) {
  switch (l) {
    case ResourceLifetime::Transient: return "transient";
    case ResourceLifetime::Persistent: return "persistent";
    case ResourceLifetime::History: return "history";
    case ResourceLifetime::HistoryPrevious: return "previous frame";
    case ResourceLifetime::Imported: return "imported";
  }
  return "?";
}

constexpr AccessMask kWriteBits = AccessShaderWrite | AccessTransferWrite | AccessHostWrite;

// Per-buffer hazard state used to derive the minimal barriers. A write must be ordered after
// earlier reads (WAR) and writes (WAW); a read after a write needs that write made visible to
// its kind of access once (RAW), after which further reads of that kind need nothing.
struct HazardState {
  AccessMask lastWrite = 0;
  bool writeSynced = true;
  AccessMask visibleTo = 0;
  AccessMask readsSince = 0;

  // Returns the barrier source mask needed before `access` (0 = none) and updates the state.
  AccessMask access(AccessMask a) {
    const AccessMask reads = a & ~kWriteBits, writes = a & kWriteBits;
    AccessMask src = 0;
    if (lastWrite) {
      if (!writeSynced) src |= lastWrite;
      if (reads & ~visibleTo) src |= lastWrite;
    }
    if (writes) src |= readsSince;
    if (src) {
      writeSynced = true;
      visibleTo |= reads;
    }
    if (writes) {
      lastWrite = writes;
      writeSynced = false;
      visibleTo = 0;
      readsSince = 0;
    } else {
      readsSince |= reads;
    }
    return src;
  }
};

}  // namespace

struct FrameGraph::Resource {
  std::string name;
  size_t bytes = 0;
  BufferUsage usage = BufferUsage::DeviceLocal;
  ResourceLifetime lifetime = ResourceLifetime::Transient;
  uint32_t partner = UINT32_MAX;  // History <-> HistoryPrevious
  bool zeroed = true;             // persistent: filled with zeros when created
  std::vector<BufferPtr> owned;   // persistent/imported: 1; history: 2 (on the History side)
  std::map<uint32_t, uint32_t> producers;  // version -> pass index
  int physical = -1;                       // transients, after compile
  int firstUse = -1, lastUse = -1;
  uint32_t executedVersion = 0;  // immediate mode: highest version already produced
};

struct FrameGraph::Pass {
  struct Access {
    uint32_t resource;
    uint32_t version;      // version read (reads) or produced (writes)
    uint32_t fromVersion;  // writes: the version replaced
    AccessMask mask;
    bool produces;
    bool readsInput;  // read, or the read half of readWrite
  };
  std::string name;
  std::vector<Access> accesses;
  std::vector<std::string> kernels;
  bool sideEffect = false;
  PassExecute exec;
  bool kept = false;
  std::set<uint32_t> touched;  // resources the last execution used (immediate-mode checks)
};

struct FrameGraph::Physical {
  BufferPtr buffer;
  size_t bytes = 0;
  BufferUsage usage = BufferUsage::DeviceLocal;
  int freeAfter = -1;  // last execution index of its current occupant
};

struct FrameGraph::ImmediateState {
  std::map<uint32_t, HazardState> hazards;  // per buffer, across the passes of a frame
};

struct FrameGraph::Frame {
  std::unique_ptr<CommandList> list;
  SubmitTicket ticket = 0;
  std::vector<std::pair<size_t, size_t>> ranges;  // command index range per pass
  std::vector<uint32_t> passes;
};

// ---------------------------------------------------------------- PassBuilder

ResourceHandle PassBuilder::read(ResourceHandle h, AccessMask access) {
  graph_.declare(pass_, h, access, false);
  return h;
}

ResourceHandle PassBuilder::write(ResourceHandle h, AccessMask access) {
  graph_.declare(pass_, h, access, true);
  return {h.id, h.version + 1};
}

ResourceHandle PassBuilder::readWrite(ResourceHandle h, AccessMask access) {
  graph_.declare(pass_, h, access | AccessShaderRead, true);
  graph_.passes_[pass_].accesses.back().readsInput = true;
  return {h.id, h.version + 1};
}

void PassBuilder::kernel(std::string_view name) {
  graph_.passes_[pass_].kernels.emplace_back(name);
}

void PassBuilder::sideEffect() { graph_.passes_[pass_].sideEffect = true; }

// ---------------------------------------------------------------- FrameGraph

FrameGraph::FrameGraph(Device& device, GraphMode mode)
    : device_(device), mode_(mode), immediate_(std::make_unique<ImmediateState>()) {}

FrameGraph::~FrameGraph() {
  try {
    waitIdle();
  } catch (...) {
    // A failed frame already reported its error to whoever waited; nothing more to do here.
  }
}

ResourceHandle FrameGraph::addResource(std::string name, size_t bytes, BufferUsage usage,
                                       ResourceLifetime lifetime, BufferPtr imported) {
  if (compiled_) throw GraphError("resource '" + name + "' added after compile()");
  if (usage == BufferUsage::Staging)
    throw GraphError("resource '" + name + "': staging buffers cannot be graph resources");
  Resource r;
  r.name = std::move(name);
  r.bytes = bytes;
  r.usage = usage;
  r.lifetime = lifetime;
  if (imported) r.owned.push_back(std::move(imported));
  resources_.push_back(std::move(r));
  return {static_cast<uint32_t>(resources_.size() - 1), 0};
}

ResourceHandle FrameGraph::createTransient(std::string name, size_t bytes, BufferUsage usage) {
  return addResource(std::move(name), bytes, usage, ResourceLifetime::Transient, nullptr);
}

ResourceHandle FrameGraph::createPersistent(std::string name, size_t bytes, BufferUsage usage,
                                            BufferContents contents) {
  ResourceHandle h = addResource(std::move(name), bytes, usage, ResourceLifetime::Persistent, nullptr);
  resources_[h.id].zeroed = contents == BufferContents::Zeros;
  return h;
}

ResourceHandle FrameGraph::createHistory(std::string name, size_t bytes, BufferUsage usage) {
  ResourceHandle cur = addResource(name, bytes, usage, ResourceLifetime::History, nullptr);
  ResourceHandle prev =
      addResource(name + "@previous", bytes, usage, ResourceLifetime::HistoryPrevious, nullptr);
  resources_[cur.id].partner = prev.id;
  resources_[prev.id].partner = cur.id;
  return cur;
}

ResourceHandle FrameGraph::previous(ResourceHandle history) const {
  const Resource& r = resource(history, "previous()");
  if (r.lifetime != ResourceLifetime::History)
    throw GraphError("previous(): '" + r.name + "' is not a history resource");
  return {r.partner, 0};
}

ResourceHandle FrameGraph::import(std::string name, BufferPtr buffer) {
  if (!buffer) throw GraphError("import(): '" + name + "' is a null buffer");
  const size_t bytes = buffer->size();
  const BufferUsage usage = buffer->usage();
  return addResource(std::move(name), bytes, usage, ResourceLifetime::Imported, std::move(buffer));
}

void FrameGraph::replaceImported(ResourceHandle h, BufferPtr buffer) {
  Resource& r = resource(h, "replaceImported()");
  if (r.lifetime != ResourceLifetime::Imported)
    throw GraphError("replaceImported(): '" + r.name + "' is not an imported resource");
  if (!buffer) throw GraphError("replaceImported(): '" + r.name + "' gets a null buffer");
  if (buffer->usage() != r.usage)
    throw GraphError("replaceImported(): '" + r.name + "' gets a buffer of another usage");
  waitIdle();  // the frame in flight still reads the old buffer
  r.bytes = buffer->size();
  r.owned.at(0) = std::move(buffer);
}

FrameGraph::Resource& FrameGraph::resource(ResourceHandle h, const char* what) {
  return const_cast<Resource&>(std::as_const(*this).resource(h, what));
}

const FrameGraph::Resource& FrameGraph::resource(ResourceHandle h, const char* what) const {
  if (!h.valid() || h.id >= resources_.size())
    throw GraphError(std::string(what) + ": invalid resource handle");
  return resources_[h.id];
}

const std::string& FrameGraph::resourceName(ResourceHandle h) const {
  return resource(h, "resourceName()").name;
}

void FrameGraph::declare(uint32_t pass, ResourceHandle h, AccessMask access, bool produces) {
  Pass& p = passes_[pass];
  Resource& r = resource(h, ("pass '" + p.name + "'").c_str());
  if (access == AccessNone)
    throw GraphError("pass '" + p.name + "': empty access to '" + r.name + "'");
  if (produces) {
    if (r.lifetime == ResourceLifetime::HistoryPrevious)
      throw GraphError("pass '" + p.name + "' writes '" + r.name +
                       "', which is last frame's contents and read only");
    const uint32_t v = h.version + 1;
    auto [it, fresh] = r.producers.emplace(v, pass);
    if (!fresh)
      throw GraphError("passes '" + passes_[it->second].name + "' and '" + p.name +
                       "' both write version " + std::to_string(v) + " of '" + r.name +
                       "' (use the handle the first write returned)");
    p.accesses.push_back({h.id, v, h.version, access, true, false});
  } else {
    p.accesses.push_back({h.id, h.version, h.version, access, false, true});
  }
}

void FrameGraph::addPass(std::string name, const std::function<void(PassBuilder&)>& setup,
                         PassExecute execute) {
  if (compiled_) throw GraphError("pass '" + name + "' added after compile()");
  for (const Pass& p : passes_)
    if (p.name == name) throw GraphError("two passes are named '" + name + "'");
  Pass pass;
  pass.name = std::move(name);
  pass.exec = std::move(execute);
  passes_.push_back(std::move(pass));
  const auto index = static_cast<uint32_t>(passes_.size() - 1);
  PassBuilder builder(*this, index);
  setup(builder);
  if (mode_ == GraphMode::Immediate) runImmediate(index);
}

void FrameGraph::checkCycles() const {
  // Edge u -> v: v must run after u. Built from versions: producer -> reader, producer of the
  // replaced version -> writer, readers of the replaced version -> writer.
  const size_t n = passes_.size();
  std::vector<std::vector<std::pair<uint32_t, std::string>>> edges(n);
  auto edge = [&](uint32_t from, uint32_t to, const std::string& why) {
    if (from != to) edges[from].push_back({to, why});
  };
  for (uint32_t pi = 0; pi < n; ++pi) {
    for (const auto& a : passes_[pi].accesses) {
      const Resource& r = resources_[a.resource];
      const uint32_t in = a.produces ? a.fromVersion : a.version;
      if (in > 0)
        if (auto it = r.producers.find(in); it != r.producers.end())
          edge(it->second, pi, "'" + r.name + "' v" + std::to_string(in));
      if (a.produces) {
        for (uint32_t qi = 0; qi < n; ++qi)
          for (const auto& b : passes_[qi].accesses)
            if (b.resource == a.resource && !b.produces && b.version == a.fromVersion)
              edge(qi, pi, "'" + r.name + "' v" + std::to_string(a.fromVersion) +
                               " must be read before it is replaced");
      }
    }
  }
  std::vector<int> color(n, 0);  // 0 new, 1 on the path, 2 done
  std::vector<std::pair<uint32_t, std::string>> path;  // pass, and the edge that led to it
  std::function<void(uint32_t)> dfs = [&](uint32_t u) {
    color[u] = 1;
    for (const auto& [v, why] : edges[u]) {
      if (color[v] == 1) {
        size_t pos = 0;
        while (path[pos].first != v) ++pos;
        std::string msg = "frame graph has a cycle: '" + passes_[v].name + "'";
        for (size_t k = pos + 1; k < path.size(); ++k)
          msg += " -> '" + passes_[path[k].first].name + "' (" + path[k].second + ")";
        msg += " -> '" + passes_[v].name + "' (" + why + ")";
        throw GraphError(msg);
      }
      if (color[v] == 0) {
        path.push_back({v, why});
        dfs(v);
        path.pop_back();
      }
    }
    color[u] = 2;
  };
  for (uint32_t u = 0; u < n; ++u)
    if (color[u] == 0) {
      path.assign(1, {u, ""});
      dfs(u);
    }
}

void FrameGraph::compile() {
  if (mode_ == GraphMode::Immediate) throw GraphError("compile() in immediate mode");
  if (compiled_) return;

  // 1. Every read names a version that exists.
  for (const Pass& p : passes_) {
    for (const auto& a : p.accesses) {
      const Resource& r = resources_[a.resource];
      const uint32_t in = a.produces ? a.fromVersion : a.version;
      const bool needsInput = a.readsInput || a.produces;
      if (!needsInput) continue;
      if (in == 0) {
        if (a.readsInput && (r.lifetime == ResourceLifetime::Transient ||
                             r.lifetime == ResourceLifetime::History))
          throw GraphError("pass '" + p.name + "' reads '" + r.name + "', which no pass writes" +
                           (r.lifetime == ResourceLifetime::History
                                ? " this frame (read previous() for last frame's contents)"
                                : ""));
      } else if (!r.producers.count(in)) {
        throw GraphError("pass '" + p.name + "' " + (a.readsInput ? "reads" : "writes over") +
                         " version " + std::to_string(in) + " of '" + r.name +
                         "', which no pass writes");
      }
    }
  }
  checkCycles();

  // 2. Cull: keep passes with outside effects or persistent outputs, and whatever they read.
  std::vector<uint32_t> work;
  for (uint32_t pi = 0; pi < passes_.size(); ++pi) {
    Pass& p = passes_[pi];
    p.kept = p.sideEffect;
    for (const auto& a : p.accesses)
      if (a.produces && resources_[a.resource].lifetime != ResourceLifetime::Transient)
        p.kept = true;
    if (p.kept) work.push_back(pi);
  }
  while (!work.empty()) {
    const uint32_t pi = work.back();
    work.pop_back();
    for (const auto& a : passes_[pi].accesses) {
      if (!a.readsInput) continue;
      const uint32_t in = a.produces ? a.fromVersion : a.version;
      const auto& prod = resources_[a.resource].producers;
      if (auto it = prod.find(in); it != prod.end() && !passes_[it->second].kept) {
        passes_[it->second].kept = true;
        work.push_back(it->second);
      }
    }
  }

  // 3. Order the kept passes: dependency edges, ties broken by the order they were added.
  const size_t n = passes_.size();
  std::vector<std::set<uint32_t>> succ(n);
  std::vector<int> indeg(n, 0);
  for (uint32_t pi = 0; pi < n; ++pi) {
    if (!passes_[pi].kept) continue;
    for (const auto& a : passes_[pi].accesses) {
      const Resource& r = resources_[a.resource];
      const uint32_t in = a.produces ? a.fromVersion : a.version;
      std::vector<uint32_t> before;
      if (in > 0)
        if (auto it = r.producers.find(in); it != r.producers.end()) before.push_back(it->second);
      if (a.produces)
        for (uint32_t qi = 0; qi < n; ++qi)
          for (const auto& b : passes_[qi].accesses)
            if (b.resource == a.resource && !b.produces && b.version == a.fromVersion)
              before.push_back(qi);
      for (uint32_t q : before)
        if (q != pi && passes_[q].kept && succ[q].insert(pi).second) ++indeg[pi];
    }
  }
  order_.clear();
  std::set<uint32_t> ready;
  for (uint32_t pi = 0; pi < n; ++pi)
    if (passes_[pi].kept && indeg[pi] == 0) ready.insert(pi);
  while (!ready.empty()) {
    const uint32_t pi = *ready.begin();
    ready.erase(ready.begin());
    order_.push_back(pi);
    for (uint32_t s : succ[pi])
      if (--indeg[s] == 0) ready.insert(s);
  }

  // 4. Lifetimes, then 5. physical buffers.
  for (Resource& r : resources_) r.firstUse = r.lastUse = -1;
  for (int i = 0; i < static_cast<int>(order_.size()); ++i)
    for (const auto& a : passes_[order_[i]].accesses) {
      Resource& r = resources_[a.resource];
      if (r.firstUse < 0) r.firstUse = i;
      r.lastUse = i;
    }
  allocate();

  // 6. Barriers from declared accesses, per buffer; aliased transients share one state.
  barriers_.clear();
  passBarriers_.assign(order_.size(), {});
  std::map<std::pair<int, uint32_t>, HazardState> state;  // (physical or -1, resource)
  passBarriers_.assign(order_.size(), {});
  for (size_t i = 0; i < order_.size(); ++i) {
    const Pass& p = passes_[order_[i]];
    std::map<std::pair<int, uint32_t>, std::pair<uint32_t, AccessMask>> combined;
    for (const auto& a : p.accesses) {
      const Resource& r = resources_[a.resource];
      auto key = r.lifetime == ResourceLifetime::Transient ? std::make_pair(r.physical, 0u)
                                                           : std::make_pair(-1, a.resource);
      auto& c = combined[key];
      c.first = a.resource;
      c.second |= a.mask;
    }
    for (const auto& [key, c] : combined) {
      const AccessMask src = state[key].access(c.second);
      if (src) {
        barriers_.push_back({p.name, resources_[c.first].name, src, c.second});
        passBarriers_[i].push_back({c.first, src, c.second});
      }
    }
  }

  // 7. Pipelines, once.
  for (uint32_t pi : order_)
    for (const auto& k : passes_[pi].kernels) device_.kernel(k);
  compiled_ = true;
}

void FrameGraph::allocate() {
  // Transients: greedy first fit over execution order into buffers of the same usage whose
  // occupant's last use is over.
  std::vector<uint32_t> transients;
  for (uint32_t id = 0; id < resources_.size(); ++id)
    if (resources_[id].lifetime == ResourceLifetime::Transient && resources_[id].firstUse >= 0)
      transients.push_back(id);
  std::sort(transients.begin(), transients.end(), [&](uint32_t a, uint32_t b) {
    return resources_[a].firstUse < resources_[b].firstUse;
  });
  for (uint32_t id : transients) {
    Resource& r = resources_[id];
    const size_t bytes = roundUp4(r.bytes);
    int best = -1;
    for (int i = 0; i < static_cast<int>(physical_.size()); ++i) {
      const Physical& ph = physical_[i];
      if (ph.usage == r.usage && ph.bytes >= bytes && ph.freeAfter < r.firstUse &&
          (best < 0 || ph.bytes < physical_[best].bytes))
        best = i;
    }
    if (best < 0) {
      physical_.push_back({nullptr, bytes, r.usage, -1});
      best = static_cast<int>(physical_.size()) - 1;
    }
    physical_[best].freeAfter = r.lastUse;
    r.physical = best;
  }
  for (Physical& ph : physical_)
    if (!ph.buffer) ph.buffer = device_.createBuffer({ph.bytes, ph.usage, "transient"});

  // Persistent and history buffers start as zeros so the first frame reads a defined state.
  auto cl = device_.createCommandList();
  for (Resource& r : resources_) {
    const size_t count = r.lifetime == ResourceLifetime::Persistent ? 1
                         : r.lifetime == ResourceLifetime::History  ? 2
                                                                    : 0;
    while (r.owned.size() < count) {
      r.owned.push_back(device_.createBuffer({roundUp4(r.bytes), r.usage, r.name}));
      if (r.zeroed) cl->fill(*r.owned.back(), 0, r.owned.back()->size(), 0);
    }
  }
  if (cl->commandCount()) device_.submitAndWait(*cl);
}

Buffer& FrameGraph::bufferFor(uint32_t id) {
  Resource& r = resources_[id];
  switch (r.lifetime) {
    case ResourceLifetime::Transient:
      if (r.physical < 0) throw GraphError("'" + r.name + "' has no buffer (unused resource)");
      return *physical_[r.physical].buffer;
    case ResourceLifetime::Persistent:
    case ResourceLifetime::Imported:
      return *r.owned.at(0);
    case ResourceLifetime::History:
      return *r.owned.at(frame_ % 2);
    case ResourceLifetime::HistoryPrevious:
      return *resources_[r.partner].owned.at((frame_ + 1) % 2);
  }
  throw GraphError("bad resource lifetime");
}

Buffer& FrameGraph::persistentBuffer(ResourceHandle h) {
  const Resource& r = resource(h, "persistentBuffer()");
  if (r.lifetime == ResourceLifetime::Transient)
    throw GraphError("persistentBuffer(): '" + r.name + "' is transient");
  if (r.lifetime == ResourceLifetime::History)  // after a frame, its contents are "previous"
    return bufferFor(r.partner);
  return bufferFor(h.id);
}

void FrameGraph::recordFrame(CommandList& list, Frame& frame) {
  for (size_t i = 0; i < order_.size(); ++i) {
    const uint32_t pi = order_[i];
    std::vector<BufferBarrier> bars;
    for (const auto& b : passBarriers_[i]) bars.push_back({&bufferFor(b.resource), b.src, b.dst});
    if (!bars.empty()) list.barrier(bars);
    const size_t begin = list.commandCount();
    PassContext ctx(*this, pi, list);
    passes_[pi].touched.clear();
    passes_[pi].exec(ctx);
    frame.ranges.push_back({begin, list.commandCount()});
    frame.passes.push_back(pi);
  }
}

void FrameGraph::finishFrame(Frame& frame) {
  if (frame.ticket) device_.wait(frame.ticket);  // 0: already waited for by submitAndWait
  const auto t = frame.list->timings();
  timings_.clear();
  for (size_t i = 0; i < frame.passes.size(); ++i) {
    PassTiming pt{passes_[frame.passes[i]].name, 0, 0};
    const auto [b, e] = frame.ranges[i];
    if (e > b && e <= t.size()) {
      pt.gpuNs = t[e - 1].endNs - t[b].startNs;
      pt.commands = e - b;
    }
    timings_.push_back(pt);
  }
  ++frame_;
}

void FrameGraph::submit() {
  if (!compiled_) compile();
  waitIdle();
  auto frame = std::make_unique<Frame>();
  frame->list = device_.createCommandList();
  recordFrame(*frame->list, *frame);
  frame->ticket = device_.submit(*frame->list);
  inFlight_ = std::move(frame);
}

void FrameGraph::waitIdle() {
  if (!inFlight_) return;
  auto frame = std::move(inFlight_);
  finishFrame(*frame);
}

void FrameGraph::execute() {
  if (mode_ == GraphMode::Immediate) {
    // The passes of this frame already ran; start the next frame from fresh versions.
    for (Resource& r : resources_) {
      r.producers.clear();
      r.executedVersion = 0;
    }
    passes_.clear();
    immediate_->hazards.clear();
    ++frame_;
    return;
  }
  if (!compiled_) compile();
  waitIdle();
  Frame frame;
  frame.list = device_.createCommandList();
  recordFrame(*frame.list, frame);
  frame.ticket = 0;
  device_.submitAndWait(*frame.list);
  finishFrame(frame);
}

void FrameGraph::runImmediate(uint32_t pi) {
  Pass& p = passes_[pi];
  for (const auto& a : p.accesses) {
    Resource& r = resources_[a.resource];
    const uint32_t in = a.produces ? a.fromVersion : a.version;
    if (a.readsInput) {
      const bool external = r.lifetime == ResourceLifetime::Persistent ||
                            r.lifetime == ResourceLifetime::Imported ||
                            r.lifetime == ResourceLifetime::HistoryPrevious;
      if (in == 0 && !external)
        throw GraphError("pass '" + p.name + "' reads '" + r.name + "', which no pass wrote");
      if (in > 0 && r.executedVersion < in)
        throw GraphError("pass '" + p.name + "' reads version " + std::to_string(in) + " of '" +
                         r.name + "', which no earlier pass wrote");
    }
    if (a.produces && a.fromVersion != r.executedVersion)
      throw GraphError("pass '" + p.name + "' writes '" + r.name + "' from version " +
                       std::to_string(a.fromVersion) + " but the latest is " +
                       std::to_string(r.executedVersion));
    if (r.lifetime == ResourceLifetime::Transient && r.physical < 0) {
      physical_.push_back({device_.createBuffer({roundUp4(r.bytes), r.usage, r.name}),
                           roundUp4(r.bytes), r.usage, -1});
      r.physical = static_cast<int>(physical_.size()) - 1;
    }
  }
  if (resources_.size() && std::any_of(resources_.begin(), resources_.end(), [](const Resource& r) {
        return (r.lifetime == ResourceLifetime::Persistent && r.owned.empty()) ||
               (r.lifetime == ResourceLifetime::History && r.owned.size() < 2);
      }))
    allocate();
  for (const auto& k : p.kernels) device_.kernel(k);

  auto list = device_.createCommandList();
  std::map<uint32_t, AccessMask> combined;
  for (const auto& a : p.accesses) combined[a.resource] |= a.mask;
  std::vector<BufferBarrier> bars;
  for (const auto& [id, mask] : combined) {
    const Resource& r = resources_[id];
    const uint32_t key = r.lifetime == ResourceLifetime::Transient
                             ? static_cast<uint32_t>(r.physical) | 0x80000000u
                             : id;
    if (AccessMask src = immediate_->hazards[key].access(mask)) {
      bars.push_back({&bufferFor(id), src, mask});
      barriers_.push_back({p.name, r.name, src, mask});
    }
  }
  if (!bars.empty()) list->barrier(bars);
  PassContext ctx(*this, pi, *list);
  p.exec(ctx);
  device_.submitAndWait(*list);
  for (const auto& a : p.accesses) {
    Resource& r = resources_[a.resource];
    if (a.produces) {
      if (!p.touched.count(a.resource))
        throw GraphError("pass '" + p.name + "' declared a write of '" + r.name +
                         "' but never accessed it");
      r.executedVersion = a.version;
    }
  }
  const auto t = list->timings();
  PassTiming pt{p.name, 0, t.size()};
  if (!t.empty()) pt.gpuNs = t.back().endNs - t.front().startNs;
  timings_.push_back(pt);
  order_.push_back(pi);
}

std::vector<std::string> FrameGraph::executionOrder() const {
  std::vector<std::string> out;
  for (uint32_t pi : order_) out.push_back(passes_[pi].name);
  return out;
}

std::vector<std::string> FrameGraph::culledPasses() const {
  std::vector<std::string> out;
  if (!compiled_) return out;
  for (const Pass& p : passes_)
    if (!p.kept) out.push_back(p.name);
  return out;
}

std::pair<int, int> FrameGraph::lifetime(ResourceHandle h) const {
  const Resource& r = resource(h, "lifetime()");
  return {r.firstUse, r.lastUse};
}

int FrameGraph::physicalIndex(ResourceHandle h) const { return resource(h, "physicalIndex()").physical; }

size_t FrameGraph::physicalBufferCount() const { return physical_.size(); }

std::string FrameGraph::graphviz() const {
  std::ostringstream o;
  o << "digraph framegraph {\n  rankdir=LR;\n  node [fontname=\"monospace\", fontsize=10];\n";
  std::set<std::pair<uint32_t, uint32_t>> versions;
  for (uint32_t pi = 0; pi < passes_.size(); ++pi) {
    const Pass& p = passes_[pi];
    o << "  p" << pi << " [shape=box, style=\"rounded" << (p.kept ? ",filled" : ",dashed")
      << "\", fillcolor=\"#dde8f7\", label=\"" << p.name << (p.kept ? "" : "\\n(culled)")
      << "\"];\n";
    for (const auto& a : p.accesses) versions.insert({a.resource, a.version});
  }
  for (const auto& [id, v] : versions) {
    const Resource& r = resources_[id];
    o << "  r" << id << "_" << v << " [shape=ellipse, label=\"" << r.name << " v" << v << "\\n"
      << lifetimeName(r.lifetime);
    if (r.physical >= 0) o << ", buffer " << r.physical;
    o << "\"];\n";
  }
  for (uint32_t pi = 0; pi < passes_.size(); ++pi) {
    const Pass& p = passes_[pi];
    for (const auto& a : p.accesses) {
      std::string barrier;
      for (const auto& b : barriers_)
        if (b.pass == p.name && b.resource == resources_[a.resource].name)
          barrier = "\\nbarrier " + accessString(b.src) + " -> " + accessString(b.dst);
      if (a.produces) {
        if (a.readsInput)
          o << "  r" << a.resource << "_" << a.fromVersion << " -> p" << pi
            << " [label=\"read" << barrier << "\"];\n";
        o << "  p" << pi << " -> r" << a.resource << "_" << a.version << " [label=\""
          << accessString(a.mask) << (a.readsInput ? "" : barrier) << "\"];\n";
      } else {
        o << "  r" << a.resource << "_" << a.version << " -> p" << pi << " [label=\""
          << accessString(a.mask) << barrier << "\"];\n";
      }
    }
  }
  o << "}\n";
  return o.str();
}

// ---------------------------------------------------------------- PassContext

const std::string& PassContext::passName() const { return graph_.passes_[pass_].name; }

Buffer& PassContext::use(ResourceHandle h, AccessMask need, const char* what) {
  FrameGraph::Pass& p = graph_.passes_[pass_];
  const FrameGraph::Resource& r = graph_.resource(h, ("pass '" + p.name + "'").c_str());
  bool declared = false, writable = false, readable = false, versionOk = false;
  for (const auto& a : p.accesses) {
    if (a.resource != h.id) continue;
    declared = true;
    writable |= a.produces;
    readable |= a.readsInput || (a.mask & ~kWriteBits) != 0;
    versionOk |= h.version == a.version || (a.produces && h.version == a.fromVersion);
  }
  if (!declared)
    throw GraphError("pass '" + p.name + "' " + what + " '" + r.name +
                     "' without declaring it");
  if (!versionOk)
    throw GraphError("pass '" + p.name + "' " + what + " '" + r.name + "' through version " +
                     std::to_string(h.version) + ", which it did not declare");
  if ((need & kWriteBits) && !writable)
    throw GraphError("pass '" + p.name + "' " + what + " '" + r.name +
                     "' but declared only a read");
  if ((need & ~kWriteBits) && !readable)
    throw GraphError("pass '" + p.name + "' " + what + " '" + r.name +
                     "' but declared only a write");
  p.touched.insert(h.id);
  return graph_.bufferFor(h.id);
}

Buffer& PassContext::buffer(ResourceHandle h) { return use(h, AccessNone, "uses"); }

const Kernel& PassContext::kernel(std::string_view name) {
  const auto& ks = graph_.passes_[pass_].kernels;
  if (std::find(ks.begin(), ks.end(), name) == ks.end())
    throw GraphError("pass '" + passName() + "' dispatches kernel '" + std::string(name) +
                     "' without declaring it");
  return graph_.device_.kernel(name);
}

void PassContext::dispatchRaw(std::string_view kernelName, Groups groups,
                              std::span<const ResourceHandle> bufs, const void* params,
                              size_t paramBytes, std::string_view label) {
  const Kernel& k = kernel(kernelName);
  std::vector<Buffer*> b;
  for (ResourceHandle h : bufs) b.push_back(&use(h, AccessNone, "binds"));
  list_.dispatch(k, groups, b, params, paramBytes, label.empty() ? kernelName : label);
}

void PassContext::dispatchIndirectRaw(std::string_view kernelName, ResourceHandle args,
                                      size_t offset, std::span<const ResourceHandle> bufs,
                                      const void* params, size_t paramBytes,
                                      std::string_view label) {
  const Kernel& k = kernel(kernelName);
  Buffer& a = use(args, AccessIndirectRead, "reads group counts from");
  std::vector<Buffer*> b;
  for (ResourceHandle h : bufs) b.push_back(&use(h, AccessNone, "binds"));
  list_.dispatchIndirect(k, a, offset, b, params, paramBytes, label.empty() ? kernelName : label);
}

void PassContext::upload(ResourceHandle dst, const void* data, size_t bytes, size_t offset) {
  list_.upload(use(dst, AccessTransferWrite, "uploads to"), offset, data, bytes);
}

void PassContext::download(ResourceHandle src, void* dst, size_t bytes, size_t offset) {
  list_.download(use(src, AccessTransferRead, "downloads from"), offset, dst, bytes);
}

void PassContext::fill(ResourceHandle dst, uint32_t value) {
  Buffer& b = use(dst, AccessTransferWrite, "fills");
  list_.fill(b, 0, b.size(), value);
}

void PassContext::copy(ResourceHandle src, ResourceHandle dst, size_t bytes) {
  Buffer& s = use(src, AccessTransferRead, "copies from");
  Buffer& d = use(dst, AccessTransferWrite, "copies to");
  list_.copy(s, 0, d, 0, bytes);
}

void PassContext::barrier(ResourceHandle h, AccessMask src, AccessMask dst) {
  BufferBarrier b{&use(h, AccessNone, "orders"), src, dst};
  list_.barrier({&b, 1});
}

}  // namespace hg
