#pragma once
// The frame graph: passes declare what they read and write; compile() culls, orders, computes
// lifetimes, aliases transient buffers and derives the minimal barriers; execute() records and
// submits one frame.
//
// Resources are buffers named by versioned handles (Filament style). write(h) and readWrite(h)
// return the next version; a read names the exact version it consumes. Handles are plain values,
// so a pass may name a version that a pass added later produces (modules can add consumers
// before producers); compile() then orders by dependency and rejects cycles.
//
// Lifetimes:
//  - transient: per frame; its first access in a frame must be a write; may share memory with
//    transients whose lifetimes do not overlap.
//  - persistent: one buffer carried across frames; version 0 is the previous frame's contents
//    (zeros on the first frame).
//  - history: two buffers swapped every frame; previous(h) names last frame's final contents
//    (read only, zeros on the first frame), h itself must be written before it is read.
//  - imported: a buffer the caller owns, treated as persistent.
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/device.h"

namespace hg {

struct ResourceHandle {
  uint32_t id = UINT32_MAX;
  uint32_t version = 0;
  bool valid() const { return id != UINT32_MAX; }
  friend bool operator==(const ResourceHandle&, const ResourceHandle&) = default;
};

enum class ResourceLifetime { Transient, Persistent, History, HistoryPrevious, Imported };
enum class BufferContents { Zeros, Undefined };

class FrameGraph;
class PassContext;

class PassBuilder {
 public:
  // Declares a read of exactly this version.
  ResourceHandle read(ResourceHandle h, AccessMask access = AccessShaderRead);
  // Declares a write that replaces the contents; returns the new version.
  ResourceHandle write(ResourceHandle h, AccessMask access = AccessShaderWrite);
  // Declares a read of h and a write of its next version in one access; returns the new version.
  ResourceHandle readWrite(ResourceHandle h,
                           AccessMask access = AccessShaderRead | AccessShaderWrite);
  // Declares a kernel the pass dispatches; compile() builds its pipeline once.
  void kernel(std::string_view name);
  // The pass has effects outside the graph (host downloads): never culled.
  void sideEffect();

 private:
  friend class FrameGraph;
  PassBuilder(FrameGraph& g, uint32_t pass) : graph_(g), pass_(pass) {}
  FrameGraph& graph_;
  uint32_t pass_;
};

using PassExecute = std::function<void(PassContext&)>;

struct PassTiming {
  std::string name;
  double gpuNs = 0;  // from the first command's start to the last command's end
  size_t commands = 0;
};

struct DeclaredBarrier {
  std::string pass;      // the pass the barrier precedes
  std::string resource;  // the resource whose access is synchronised
  AccessMask src = AccessNone;
  AccessMask dst = AccessNone;
};

enum class GraphMode {
  Compiled,   // addPass only records; compile() then execute() per frame
  Immediate,  // each pass runs as it is added (debugging), every declared access checked
};

class FrameGraph {
 public:
  explicit FrameGraph(Device& device, GraphMode mode = GraphMode::Compiled);
  ~FrameGraph();
  FrameGraph(const FrameGraph&) = delete;
  FrameGraph& operator=(const FrameGraph&) = delete;

  ResourceHandle createTransient(std::string name, size_t bytes,
                                 BufferUsage usage = BufferUsage::DeviceLocal);
  // Zeros: the first frame reads zeros. Undefined: the passes write every word before they read
  // it, and a large buffer costs nothing until used (no pass over its memory when created).
  ResourceHandle createPersistent(std::string name, size_t bytes,
                                  BufferUsage usage = BufferUsage::DeviceLocal,
                                  BufferContents contents = BufferContents::Zeros);
  ResourceHandle createHistory(std::string name, size_t bytes,
                               BufferUsage usage = BufferUsage::DeviceLocal);
  ResourceHandle previous(ResourceHandle history) const;
  ResourceHandle import(std::string name, BufferPtr buffer);
  // Between frames: an imported resource is backed by `buffer` from the next frame on (a pool
  // that had to grow). The compiled order and barriers stay valid; the usage must not change.
  void replaceImported(ResourceHandle h, BufferPtr buffer);

  // `setup` declares the pass's accesses; `execute` records its commands each frame.
  void addPass(std::string name, const std::function<void(PassBuilder&)>& setup,
               PassExecute execute);

  void compile();
  // Records, submits and waits for one frame.
  void execute();
  // Submits one frame without waiting; waits for the previous frame first (one in flight).
  void submit();
  void waitIdle();

  // --- introspection (valid after compile) ---
  std::vector<std::string> executionOrder() const;  // kept passes in order
  std::vector<std::string> culledPasses() const;
  const std::vector<DeclaredBarrier>& barriers() const { return barriers_; }
  // First and last index into executionOrder() that uses the resource; {-1,-1} when unused.
  std::pair<int, int> lifetime(ResourceHandle h) const;
  // Physical buffer index of a resource (transients that share an index alias each other).
  int physicalIndex(ResourceHandle h) const;
  size_t physicalBufferCount() const;
  std::string graphviz() const;
  // Per-pass GPU timings of the last completed frame, in execution order.
  const std::vector<PassTiming>& passTimings() const { return timings_; }
  uint64_t frameIndex() const { return frame_; }
  const std::string& resourceName(ResourceHandle h) const;
  Device& device() { return device_; }
  // The buffer currently backing a persistent/history/imported resource (host read-back).
  Buffer& persistentBuffer(ResourceHandle h);

 private:
  friend class PassBuilder;
  friend class PassContext;
  struct Resource;
  struct Pass;
  struct Physical;
  struct Frame;
  struct ImmediateState;
  struct PassBarrier {
    uint32_t resource;
    AccessMask src, dst;
  };

  ResourceHandle addResource(std::string name, size_t bytes, BufferUsage usage,
                             ResourceLifetime lifetime, BufferPtr imported);
  void declare(uint32_t pass, ResourceHandle h, AccessMask access, bool produces);
  Resource& resource(ResourceHandle h, const char* what);
  const Resource& resource(ResourceHandle h, const char* what) const;
  void checkCycles() const;
  void allocate();
  Buffer& bufferFor(uint32_t resourceId);
  void recordFrame(CommandList& list, Frame& frame);
  void runImmediate(uint32_t pass);
  void finishFrame(Frame& frame);

  Device& device_;
  GraphMode mode_;
  std::vector<Resource> resources_;
  std::vector<Pass> passes_;
  std::vector<Physical> physical_;
  std::vector<uint32_t> order_;  // kept pass indices in execution order
  std::vector<DeclaredBarrier> barriers_;
  std::vector<std::vector<PassBarrier>> passBarriers_;  // per order_ entry
  std::unique_ptr<ImmediateState> immediate_;
  std::vector<PassTiming> timings_;
  std::unique_ptr<Frame> inFlight_;
  bool compiled_ = false;
  uint64_t frame_ = 0;
};

// What a pass sees while it records: only the resources it declared, checked on every use.
class PassContext {
 public:
  Device& device() { return graph_.device_; }
  uint64_t frameIndex() const { return graph_.frame_; }
  const std::string& passName() const;

  Buffer& buffer(ResourceHandle h);

  template <class P>
  void dispatch(std::string_view kernel, Groups groups, std::initializer_list<ResourceHandle> bufs,
                const P& params, std::string_view label = {}) {
    dispatchRaw(kernel, groups, bufs, &params, sizeof(P), label);
  }
  void dispatch(std::string_view kernel, Groups groups, std::initializer_list<ResourceHandle> bufs,
                std::string_view label = {}) {
    dispatchRaw(kernel, groups, bufs, nullptr, 0, label);
  }
  template <class P>
  void dispatchIndirect(std::string_view kernel, ResourceHandle args, size_t offset,
                        std::initializer_list<ResourceHandle> bufs, const P& params,
                        std::string_view label = {}) {
    dispatchIndirectRaw(kernel, args, offset, bufs, &params, sizeof(P), label);
  }
  void dispatchRaw(std::string_view kernel, Groups groups, std::span<const ResourceHandle> bufs,
                   const void* params, size_t paramBytes, std::string_view label);
  void dispatchIndirectRaw(std::string_view kernel, ResourceHandle args, size_t offset,
                           std::span<const ResourceHandle> bufs, const void* params,
                           size_t paramBytes, std::string_view label);
  void upload(ResourceHandle dst, const void* data, size_t bytes, size_t offset = 0);
  void download(ResourceHandle src, void* dst, size_t bytes, size_t offset = 0);
  void fill(ResourceHandle dst, uint32_t value);
  void copy(ResourceHandle src, ResourceHandle dst, size_t bytes);
  // Orders two commands of this pass on one of its resources (the graph only orders passes).
  void barrier(ResourceHandle h, AccessMask src, AccessMask dst);

 private:
  friend class FrameGraph;
  PassContext(FrameGraph& g, uint32_t pass, CommandList& list) : graph_(g), pass_(pass), list_(list) {}
  Buffer& use(ResourceHandle h, AccessMask need, const char* what);
  const Kernel& kernel(std::string_view name);

  FrameGraph& graph_;
  uint32_t pass_;
  CommandList& list_;
};

}  // namespace hg
