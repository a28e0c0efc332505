#pragma once
// The device interface every backend (cpu, vulkan, opencl) implements.
//
// Work is recorded into a CommandList and submitted to the device; submission is asynchronous
// and returns a ticket to wait on. Dispatches bind storage buffers to slots 0..n-1 in order and
// pass a small parameter block (push constants in Vulkan, a by-value struct argument in OpenCL).
// Ordering between commands is only what barrier() establishes: a backend may overlap commands
// that no barrier separates (OpenCL runs an out-of-order queue where the driver has one), so the
// frame graph derives the barriers from declared accesses and records exactly those.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/kernel_registry.h"

namespace hg {

enum class BackendKind { Cpu, Vulkan, OpenCL };
std::string_view backendName(BackendKind kind);

enum class BufferUsage {
  DeviceLocal,  // fastest for kernels; host access only through upload/download
  HostVisible,  // kernels use it and the host can map it (persistently mapped)
  Staging,      // host-mapped transfer source/destination; not bound to kernels
};

struct BufferDesc {
  size_t size = 0;
  BufferUsage usage = BufferUsage::DeviceLocal;
  std::string name;
};

class Buffer {
 public:
  virtual ~Buffer() = default;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  size_t size() const { return desc_.size; }
  BufferUsage usage() const { return desc_.usage; }
  const std::string& name() const { return desc_.name; }
  // Host pointer of a HostVisible or Staging buffer, nullptr for DeviceLocal.
  virtual void* mapped() { return nullptr; }

 protected:
  explicit Buffer(BufferDesc desc) : desc_(std::move(desc)) {}

 private:
  BufferDesc desc_;
};
using BufferPtr = std::shared_ptr<Buffer>;

// Access kinds, combinable; barriers are expressed in these.
enum Access : uint32_t {
  AccessNone = 0,
  AccessShaderRead = 1u << 0,
  AccessShaderWrite = 1u << 1,
  AccessIndirectRead = 1u << 2,  // read as dispatch group counts
  AccessTransferRead = 1u << 3,
  AccessTransferWrite = 1u << 4,
  AccessHostRead = 1u << 5,
  AccessHostWrite = 1u << 6,
};
using AccessMask = uint32_t;
constexpr bool isWrite(AccessMask a) {
  return (a & (AccessShaderWrite | AccessTransferWrite | AccessHostWrite)) != 0;
}
std::string accessString(AccessMask a);

// Everything recorded before the barrier that accessed `buffer` with `src` completes, and its
// writes are visible, before anything recorded after it accesses `buffer` with `dst`.
struct BufferBarrier {
  Buffer* buffer = nullptr;
  AccessMask src = AccessNone;
  AccessMask dst = AccessNone;
};

// Kernel as prepared by one device (a pipeline, a cl_kernel, a CPU function).
class Kernel {
 public:
  virtual ~Kernel() = default;
  const KernelDesc& desc() const { return desc_; }

 protected:
  explicit Kernel(const KernelDesc& desc) : desc_(desc) {}

 private:
  const KernelDesc& desc_;
};

using Groups = std::array<uint32_t, 3>;

// Layout of the group counts an indirect dispatch reads (VkDispatchIndirectCommand).
struct IndirectGroups {
  uint32_t x, y, z;
};

struct CommandTiming {
  std::string label;
  double startNs = 0;  // relative to the first command of the submission
  double endNs = 0;
  double durationNs() const { return endNs - startNs; }
};

class CommandList {
 public:
  virtual ~CommandList() = default;

  virtual void dispatch(const Kernel& kernel, Groups groups, std::span<Buffer* const> buffers,
                        const void* params, size_t paramBytes, std::string_view label = {}) = 0;
  // Group counts are read from `args` at `offset` (an IndirectGroups) when the command runs;
  // an earlier command may have written them.
  virtual void dispatchIndirect(const Kernel& kernel, Buffer& args, size_t offset,
                                std::span<Buffer* const> buffers, const void* params,
                                size_t paramBytes, std::string_view label = {}) = 0;
  virtual void barrier(std::span<const BufferBarrier> barriers) = 0;
  virtual void copy(Buffer& src, size_t srcOffset, Buffer& dst, size_t dstOffset,
                    size_t bytes) = 0;
  // `data` is copied when recorded; the caller may free it afterwards.
  virtual void upload(Buffer& dst, size_t offset, const void* data, size_t bytes) = 0;
  // `dst` is filled when the submission completes; it must stay alive until then.
  virtual void download(Buffer& src, size_t offset, void* dst, size_t bytes) = 0;
  // Fills with a repeated 32-bit value; offset and bytes multiples of 4.
  virtual void fill(Buffer& dst, size_t offset, size_t bytes, uint32_t value) = 0;

  // One entry per dispatch/copy/upload/download/fill, valid after the submission completed.
  virtual std::vector<CommandTiming> timings() const = 0;
  size_t commandCount() const { return commands_; }

 protected:
  size_t commands_ = 0;
};

struct DeviceInfo {
  BackendKind backend = BackendKind::Cpu;
  std::string deviceName;
  std::string driver;       // driver name and version
  std::string api;          // API version the device offers
  uint32_t computeUnits = 0;
};

using SubmitTicket = uint64_t;

class Device {
 public:
  virtual ~Device() = default;

  virtual const DeviceInfo& info() const = 0;
  BackendKind kind() const { return info().backend; }

  virtual BufferPtr createBuffer(const BufferDesc& desc) = 0;
  // Synchronous transfers outside any command list.
  virtual void upload(Buffer& dst, size_t offset, const void* data, size_t bytes) = 0;
  virtual void download(Buffer& src, size_t offset, void* dst, size_t bytes) = 0;

  // Looks the kernel up in the global registry and prepares it once (pipeline, program);
  // later calls return the same object. Throws std::out_of_range for an unknown name and
  // DeviceError when the backend cannot build it (with the compiler's log).
  virtual const Kernel& kernel(std::string_view name) = 0;

  virtual std::unique_ptr<CommandList> createCommandList() = 0;
  // Starts execution and returns at once; the list must outlive the wait.
  virtual SubmitTicket submit(CommandList& list) = 0;
  virtual void wait(SubmitTicket ticket) = 0;
  // A backend may run the list on the calling thread here (the CPU backend does, so the data
  // the caller just wrote stays in its core's cache).
  virtual void submitAndWait(CommandList& list) { wait(submit(list)); }

  // True where the hardware reads group counts itself; otherwise the backend reads them back
  // to the host at that point of the list (correct, but a synchronisation point).
  virtual bool nativeIndirectDispatch() const = 0;

  // True where every buffer, of any usage, is host memory that the host may read and write in
  // place between submissions (the CPU backend; ggml's is_host): a HostVisible buffer then costs
  // nothing, so a result the host reads is better kept in one than downloaded. False where a
  // read must go through download() (a GPU; the fault-injecting device, which checks them all).
  virtual bool hostMemory() const { return false; }

  // Messages the driver's debug layer produced so far (Vulkan validation); tests fail on any.
  virtual std::vector<std::string> debugMessages() const { return {}; }
};

// Argument checks every backend makes before recording, so misuse fails the same way
// everywhere: std::invalid_argument for bad bindings, std::out_of_range for bad ranges.
void checkDispatchArgs(const KernelDesc& kernel, std::span<Buffer* const> buffers,
                       const void* params, size_t paramBytes);
void checkBufferRange(const Buffer& buffer, size_t offset, size_t bytes, const char* what);
void checkFillRange(const Buffer& buffer, size_t offset, size_t bytes);

}  // namespace hg
