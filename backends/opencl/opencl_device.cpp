#include "backends/opencl/opencl_device.h"

#include <CL/cl.h>
#include <CL/cl_ext.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <iterator>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "backends/backend_module.h"
#include "engine/disk_cache.h"
#include "engine/error.h"

namespace hg {
namespace {

const char* clErrorName(cl_int e) {
  switch (e) {
#define HG_CL_ERR(x) \
  case x:            \
    return #x;
    HG_CL_ERR(CL_SUCCESS)
    HG_CL_ERR(CL_DEVICE_NOT_FOUND)
    HG_CL_ERR(CL_DEVICE_NOT_AVAILABLE)
    HG_CL_ERR(CL_COMPILER_NOT_AVAILABLE)
    HG_CL_ERR(CL_MEM_OBJECT_ALLOCATION_FAILURE)
    HG_CL_ERR(CL_OUT_OF_RESOURCES)
    HG_CL_ERR(CL_OUT_OF_HOST_MEMORY)
    HG_CL_ERR(CL_PROFILING_INFO_NOT_AVAILABLE)
    HG_CL_ERR(CL_MEM_COPY_OVERLAP)
    HG_CL_ERR(CL_IMAGE_FORMAT_MISMATCH)
    HG_CL_ERR(CL_IMAGE_FORMAT_NOT_SUPPORTED)
    HG_CL_ERR(CL_BUILD_PROGRAM_FAILURE)
    HG_CL_ERR(CL_MAP_FAILURE)
    HG_CL_ERR(CL_MISALIGNED_SUB_BUFFER_OFFSET)
    HG_CL_ERR(CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST)
    HG_CL_ERR(CL_COMPILE_PROGRAM_FAILURE)
    HG_CL_ERR(CL_LINKER_NOT_AVAILABLE)
    HG_CL_ERR(CL_LINK_PROGRAM_FAILURE)
    HG_CL_ERR(CL_DEVICE_PARTITION_FAILED)
    HG_CL_ERR(CL_KERNEL_ARG_INFO_NOT_AVAILABLE)
    HG_CL_ERR(CL_INVALID_VALUE)
    HG_CL_ERR(CL_INVALID_DEVICE_TYPE)
    HG_CL_ERR(CL_INVALID_PLATFORM)
    HG_CL_ERR(CL_INVALID_DEVICE)
    HG_CL_ERR(CL_INVALID_CONTEXT)
    HG_CL_ERR(CL_INVALID_QUEUE_PROPERTIES)
    HG_CL_ERR(CL_INVALID_COMMAND_QUEUE)
    HG_CL_ERR(CL_INVALID_HOST_PTR)
    HG_CL_ERR(CL_INVALID_MEM_OBJECT)
    HG_CL_ERR(CL_INVALID_IMAGE_FORMAT_DESCRIPTOR)
    HG_CL_ERR(CL_INVALID_IMAGE_SIZE)
    HG_CL_ERR(CL_INVALID_SAMPLER)
    HG_CL_ERR(CL_INVALID_BINARY)
    HG_CL_ERR(CL_INVALID_BUILD_OPTIONS)
    HG_CL_ERR(CL_INVALID_PROGRAM)
    HG_CL_ERR(CL_INVALID_PROGRAM_EXECUTABLE)
    HG_CL_ERR(CL_INVALID_KERNEL_NAME)
    HG_CL_ERR(CL_INVALID_KERNEL_DEFINITION)
    HG_CL_ERR(CL_INVALID_KERNEL)
    HG_CL_ERR(CL_INVALID_ARG_INDEX)
    HG_CL_ERR(CL_INVALID_ARG_VALUE)
    HG_CL_ERR(CL_INVALID_ARG_SIZE)
    HG_CL_ERR(CL_INVALID_KERNEL_ARGS)
    HG_CL_ERR(CL_INVALID_WORK_DIMENSION)
    HG_CL_ERR(CL_INVALID_WORK_GROUP_SIZE)
    HG_CL_ERR(CL_INVALID_WORK_ITEM_SIZE)
    HG_CL_ERR(CL_INVALID_GLOBAL_OFFSET)
    HG_CL_ERR(CL_INVALID_EVENT_WAIT_LIST)
    HG_CL_ERR(CL_INVALID_EVENT)
    HG_CL_ERR(CL_INVALID_OPERATION)
    HG_CL_ERR(CL_INVALID_GL_OBJECT)
    HG_CL_ERR(CL_INVALID_BUFFER_SIZE)
    HG_CL_ERR(CL_INVALID_MIP_LEVEL)
    HG_CL_ERR(CL_INVALID_GLOBAL_WORK_SIZE)
    HG_CL_ERR(CL_INVALID_PROPERTY)
    HG_CL_ERR(CL_INVALID_IMAGE_DESCRIPTOR)
    HG_CL_ERR(CL_INVALID_COMPILER_OPTIONS)
    HG_CL_ERR(CL_INVALID_LINKER_OPTIONS)
    HG_CL_ERR(CL_INVALID_DEVICE_PARTITION_COUNT)
    HG_CL_ERR(CL_PLATFORM_NOT_FOUND_KHR)
#undef HG_CL_ERR
    default:
      return "unknown OpenCL error";
  }
}

std::string clErrorString(cl_int e) {
  return std::string(clErrorName(e)) + " (" + std::to_string(e) + ")";
}

void check(cl_int err, const char* call, std::string_view what = {}) {
  if (err == CL_SUCCESS) return;
  std::string msg = std::string("opencl: ") + call;
  if (!what.empty()) msg += " (" + std::string(what) + ")";
  throw DeviceError(msg + " failed: " + clErrorString(err));
}

// Owns one reference to a CL object.
template <class T, cl_int(CL_API_CALL* Release)(T)>
class Handle {
 public:
  Handle() = default;
  explicit Handle(T h) : h_(h) {}
  Handle(Handle&& o) noexcept : h_(std::exchange(o.h_, nullptr)) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      h_ = std::exchange(o.h_, nullptr);
    }
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (h_) Release(h_);
    h_ = nullptr;
  }
  T get() const { return h_; }
  explicit operator bool() const { return h_ != nullptr; }

 private:
  T h_ = nullptr;
};
using ContextHandle = Handle<cl_context, clReleaseContext>;
using QueueHandle = Handle<cl_command_queue, clReleaseCommandQueue>;
using ProgramHandle = Handle<cl_program, clReleaseProgram>;
using KernelHandle = Handle<cl_kernel, clReleaseKernel>;
using MemHandle = Handle<cl_mem, clReleaseMemObject>;

std::string trimNul(std::string s) {
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

std::string platformString(cl_platform_id p, cl_platform_info what) {
  size_t n = 0;
  if (clGetPlatformInfo(p, what, 0, nullptr, &n) != CL_SUCCESS || n == 0) return {};
  std::string s(n, '\0');
  if (clGetPlatformInfo(p, what, n, s.data(), nullptr) != CL_SUCCESS) return {};
  return trimNul(std::move(s));
}

std::string deviceString(cl_device_id d, cl_device_info what) {
  size_t n = 0;
  if (clGetDeviceInfo(d, what, 0, nullptr, &n) != CL_SUCCESS || n == 0) return {};
  std::string s(n, '\0');
  if (clGetDeviceInfo(d, what, n, s.data(), nullptr) != CL_SUCCESS) return {};
  return trimNul(std::move(s));
}

template <class T>
T deviceValue(cl_device_id d, cl_device_info what, T fallback) {
  T v{};
  return clGetDeviceInfo(d, what, sizeof v, &v, nullptr) == CL_SUCCESS ? v : fallback;
}

std::vector<cl_platform_id> listPlatforms() {
  cl_uint n = 0;
  const cl_int err = clGetPlatformIDs(0, nullptr, &n);
  if (err == CL_PLATFORM_NOT_FOUND_KHR || (err == CL_SUCCESS && n == 0))
    throw BackendUnavailable("opencl: no OpenCL platform installed (no ICD found)");
  if (err != CL_SUCCESS)
    throw BackendUnavailable("opencl: clGetPlatformIDs failed: " + clErrorString(err));
  std::vector<cl_platform_id> ids(n);
  const cl_int err2 = clGetPlatformIDs(n, ids.data(), &n);
  if (err2 != CL_SUCCESS)
    throw BackendUnavailable("opencl: clGetPlatformIDs failed: " + clErrorString(err2));
  ids.resize(n);
  return ids;
}

// A platform whose devices cannot be listed counts as having none.
std::vector<cl_device_id> listDevices(cl_platform_id p) {
  cl_uint n = 0;
  if (clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 0, nullptr, &n) != CL_SUCCESS || n == 0) return {};
  std::vector<cl_device_id> ids(n);
  if (clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, n, ids.data(), &n) != CL_SUCCESS) return {};
  ids.resize(n);
  return ids;
}

// One line, as every error the CLI prints: " platform 0 'PoCL' (device 0 'x', device 1 'y');".
std::string describeSystem(const std::vector<cl_platform_id>& platforms) {
  std::string s;
  for (size_t i = 0; i < platforms.size(); ++i) {
    s += std::string(i ? "; " : " ") + "platform " + std::to_string(i) + " '" +
         platformString(platforms[i], CL_PLATFORM_NAME) + "' (";
    const auto devices = listDevices(platforms[i]);
    if (devices.empty()) s += "no devices";
    for (size_t j = 0; j < devices.size(); ++j)
      s += std::string(j ? ", " : "") + "device " + std::to_string(j) + " '" +
           deviceString(devices[j], CL_DEVICE_NAME) + "'";
    s += ")";
  }
  return s;
}

struct Selection {
  cl_platform_id platform = nullptr;
  cl_device_id device = nullptr;
};

Selection selectDevice(const BackendOptions& options) {
  const int wantPlatform =
      options.openclPlatform >= 0 ? options.openclPlatform : envInt("HULLGRAPH_CL_PLATFORM", -1);
  const int wantDevice =
      options.openclDevice >= 0 ? options.openclDevice : envInt("HULLGRAPH_CL_DEVICE", -1);
  const auto platforms = listPlatforms();
  size_t p = 0;
  std::vector<cl_device_id> devices;
  if (wantPlatform >= 0) {
    if (static_cast<size_t>(wantPlatform) >= platforms.size())
      throw BackendUnavailable("opencl: platform index " + std::to_string(wantPlatform) +
                               " out of range; available:" + describeSystem(platforms));
    p = static_cast<size_t>(wantPlatform);
    devices = listDevices(platforms[p]);
    if (devices.empty())
      throw BackendUnavailable("opencl: platform " + std::to_string(p) +
                               " has no devices; available:" + describeSystem(platforms));
  } else {
    for (p = 0; p < platforms.size(); ++p) {
      devices = listDevices(platforms[p]);
      if (!devices.empty()) break;
    }
    if (devices.empty())
      throw BackendUnavailable("opencl: no OpenCL device found; platforms:" +
                               describeSystem(platforms));
  }
  const size_t d = wantDevice >= 0 ? static_cast<size_t>(wantDevice) : 0;
  if (d >= devices.size())
    throw BackendUnavailable("opencl: device index " + std::to_string(d) +
                             " out of range on platform " + std::to_string(p) +
                             "; available:" + describeSystem(platforms));
  return {platforms[p], devices[d]};
}

// Identifies the device objects belong to; unlike its address, never reused by a later device.
using DeviceId = uint64_t;
std::atomic<DeviceId> nextDeviceId{1};

void CL_CALLBACK freeHostMemory(cl_mem, void* p) { std::free(p); }

class OpenCLBuffer final : public Buffer {
 public:
  OpenCLBuffer(const BufferDesc& desc, DeviceId owner, cl_context context, cl_command_queue queue,
               size_t hostAlign)
      : Buffer(desc), owner_(owner) {
    // CL buffers cannot be empty, and a size rounded to 4 lets fill() cover the whole buffer.
    clSize_ = std::max<size_t>(4, (desc.size + 3) & ~size_t{3});
    cl_int err = CL_SUCCESS;
    if (desc.usage == BufferUsage::DeviceLocal) {
      mem_ = MemHandle(clCreateBuffer(context, CL_MEM_READ_WRITE, clSize_, nullptr, &err));
      check(err, "clCreateBuffer", desc.name);
      const cl_uint zero = 0;
      cl_event ev = nullptr;
      check(clEnqueueFillBuffer(queue, mem_.get(), &zero, sizeof zero, 0, clSize_, 0, nullptr, &ev),
            "clEnqueueFillBuffer", desc.name);
      // The queue may be out of order: nothing later would wait for this fill otherwise.
      err = clWaitForEvents(1, &ev);
      clReleaseEvent(ev);
      check(err, "clWaitForEvents", desc.name);
      return;
    }
    const size_t hostBytes = (clSize_ + hostAlign - 1) / hostAlign * hostAlign;
    host_ = std::aligned_alloc(hostAlign, hostBytes);
    if (!host_) throw DeviceError("opencl: out of host memory for buffer '" + desc.name + "'");
    std::memset(host_, 0, hostBytes);
    mem_ = MemHandle(
        clCreateBuffer(context, CL_MEM_READ_WRITE | CL_MEM_USE_HOST_PTR, clSize_, host_, &err));
    if (err != CL_SUCCESS) {
      std::free(host_);
      check(err, "clCreateBuffer", desc.name);
    }
    // The driver may still use the memory after our release (commands in flight); let it free
    // the memory when it destroys the object.
    freeByDriver_ =
        clSetMemObjectDestructorCallback(mem_.get(), freeHostMemory, host_) == CL_SUCCESS;
  }
  ~OpenCLBuffer() override {
    mem_.reset();
    if (!freeByDriver_) std::free(host_);
  }

  void* mapped() override { return host_; }
  bool hostBacked() const { return host_ != nullptr; }
  unsigned char* host() const { return static_cast<unsigned char*>(host_); }
  cl_mem mem() const { return mem_.get(); }
  size_t clSize() const { return clSize_; }
  DeviceId owner() const { return owner_; }

 private:
  DeviceId owner_;
  size_t clSize_ = 0;
  void* host_ = nullptr;
  bool freeByDriver_ = false;
  MemHandle mem_;
};

class OpenCLKernel final : public Kernel {
 public:
  OpenCLKernel(const KernelDesc& d, DeviceId owner, KernelHandle k)
      : Kernel(d), owner_(owner), kernel_(std::move(k)) {}
  cl_kernel handle() const { return kernel_.get(); }
  DeviceId owner() const { return owner_; }

 private:
  DeviceId owner_;
  KernelHandle kernel_;
};

class OpenCLCommandList;

// What a submitted list left on the queue, shared by the device (wait) and the list (whose
// destructor must not return while commands still read its upload payloads).
struct Submission {
  struct Timed {
    std::string label;
    cl_event first = nullptr;  // null: the command enqueued nothing
    cl_event last = nullptr;
  };
  std::mutex mu;
  std::atomic<bool> done{false};
  bool errorReported = false;
  std::string error;
  OpenCLCommandList* list = nullptr;
  std::vector<cl_event> events;  // owned: every event enqueued for the list
  std::vector<MemHandle> temps;  // scratch buffers of overlapping copies
  std::vector<Timed> timed;      // one per recorded command, in recording order
};

class OpenCLCommandList final : public CommandList {
 public:
  explicit OpenCLCommandList(DeviceId owner) : owner_(owner) {}
  ~OpenCLCommandList() override;

  void dispatch(const Kernel& kernel, Groups groups, std::span<Buffer* const> buffers,
                const void* params, size_t paramBytes, std::string_view label) override {
    Op op = bind(Op::Dispatch, kernel, buffers, params, paramBytes, label);
    op.groups = groups;
    record(std::move(op));
  }

  void dispatchIndirect(const Kernel& kernel, Buffer& args, size_t offset,
                        std::span<Buffer* const> buffers, const void* params, size_t paramBytes,
                        std::string_view label) override {
    checkBufferRange(args, offset, sizeof(IndirectGroups), "dispatchIndirect");
    Op op = bind(Op::DispatchIndirect, kernel, buffers, params, paramBytes, label);
    op.src = &own(args);
    op.srcOffset = offset;
    record(std::move(op));
  }

  void barrier(std::span<const BufferBarrier> barriers) override {
    Op op;
    op.kind = Op::Barrier;
    for (const auto& b : barriers) {
      if (!b.buffer) throw std::invalid_argument("barrier: null buffer");
      op.buffers.push_back(&own(*b.buffer));
    }
    ops_.push_back(std::move(op));
  }

  void copy(Buffer& src, size_t srcOffset, Buffer& dst, size_t dstOffset, size_t bytes) override {
    checkBufferRange(src, srcOffset, bytes, "copy source");
    checkBufferRange(dst, dstOffset, bytes, "copy destination");
    Op op;
    op.kind = Op::Copy;
    op.label = "copy";
    op.src = &own(src);
    op.dst = &own(dst);
    op.srcOffset = srcOffset;
    op.dstOffset = dstOffset;
    op.size = bytes;
    record(std::move(op));
  }

  void upload(Buffer& dst, size_t offset, const void* data, size_t bytes) override {
    checkBufferRange(dst, offset, bytes, "upload");
    if (bytes && !data) throw std::invalid_argument("upload: null data");
    Op op;
    op.kind = Op::Upload;
    op.label = "upload";
    op.dst = &own(dst);
    op.dstOffset = offset;
    op.size = bytes;
    op.bytes.assign(static_cast<const unsigned char*>(data),
                    static_cast<const unsigned char*>(data) + bytes);
    record(std::move(op));
  }

  void download(Buffer& src, size_t offset, void* dst, size_t bytes) override {
    checkBufferRange(src, offset, bytes, "download");
    if (bytes && !dst) throw std::invalid_argument("download: null destination");
    Op op;
    op.kind = Op::Download;
    op.label = "download";
    op.src = &own(src);
    op.srcOffset = offset;
    op.size = bytes;
    op.hostDst = dst;
    record(std::move(op));
  }

  void fill(Buffer& dst, size_t offset, size_t bytes, uint32_t value) override {
    checkFillRange(dst, offset, bytes);
    Op op;
    op.kind = Op::Fill;
    op.label = "fill";
    op.dst = &own(dst);
    op.dstOffset = offset;
    op.size = bytes;
    op.value = value;
    record(std::move(op));
  }

  std::vector<CommandTiming> timings() const override { return timings_; }

 private:
  friend class OpenCLDevice;
  friend void finishLocked(Submission& s);

  struct Op {
    enum Kind { Dispatch, DispatchIndirect, Barrier, Copy, Upload, Download, Fill } kind = Barrier;
    std::string label;
    const OpenCLKernel* kernel = nullptr;
    Groups groups{0, 0, 0};
    std::vector<OpenCLBuffer*> buffers;  // a dispatch's bindings, or the buffers a barrier covers
    std::vector<unsigned char> bytes;    // parameter block, or upload payload
    OpenCLBuffer* src = nullptr;         // copy/download source, indirect args
    OpenCLBuffer* dst = nullptr;         // copy/upload/fill destination
    size_t srcOffset = 0, dstOffset = 0, size = 0;
    void* hostDst = nullptr;
    uint32_t value = 0;
  };

  OpenCLBuffer& own(Buffer& b) const {
    auto* cb = dynamic_cast<OpenCLBuffer*>(&b);
    if (!cb || cb->owner() != owner_)
      throw std::invalid_argument("buffer '" + b.name() + "' belongs to another device");
    return *cb;
  }

  Op bind(Op::Kind kind, const Kernel& kernel, std::span<Buffer* const> buffers, const void* params,
          size_t paramBytes, std::string_view label) const {
    const KernelDesc& d = kernel.desc();
    const auto* k = dynamic_cast<const OpenCLKernel*>(&kernel);
    if (!k || k->owner() != owner_)
      throw std::invalid_argument(d.name + ": kernel belongs to another device");
    checkDispatchArgs(d, buffers, params, paramBytes);
    Op op;
    op.kind = kind;
    op.label = label.empty() ? d.name : std::string(label);
    op.kernel = k;
    for (Buffer* b : buffers) op.buffers.push_back(&own(*b));
    op.bytes.assign(static_cast<const unsigned char*>(params),
                    static_cast<const unsigned char*>(params) + paramBytes);
    return op;
  }

  void record(Op op) {
    ops_.push_back(std::move(op));
    ++commands_;
  }

  DeviceId owner_;
  std::vector<Op> ops_;
  std::vector<CommandTiming> timings_;
  bool submitted_ = false;
  std::shared_ptr<Submission> submission_;
};

cl_ulong profilingTime(cl_event ev, cl_profiling_info what, std::string* error) {
  cl_ulong t = 0;
  const cl_int err = clGetEventProfilingInfo(ev, what, sizeof t, &t, nullptr);
  if (err != CL_SUCCESS && error->empty())
    *error = "opencl: clGetEventProfilingInfo failed: " + clErrorString(err);
  return t;
}

std::string describeFailure(const Submission& s, cl_int waitErr) {
  auto failed = [](cl_event ev) {
    cl_int status = CL_COMPLETE;
    clGetEventInfo(ev, CL_EVENT_COMMAND_EXECUTION_STATUS, sizeof status, &status, nullptr);
    return status < 0 ? status : CL_SUCCESS;
  };
  for (const auto& t : s.timed)
    for (cl_event ev : {t.first, t.last})
      if (ev)
        if (cl_int st = failed(ev); st != CL_SUCCESS)
          return "opencl: command '" + t.label + "' failed: " + clErrorString(st);
  for (cl_event ev : s.events)
    if (cl_int st = failed(ev); st != CL_SUCCESS)
      return "opencl: a host-memory transfer of the submission failed: " + clErrorString(st);
  return "opencl: clWaitForEvents failed: " + clErrorString(waitErr);
}

// Waits for everything the submission enqueued, hands the timings to its list and releases
// the events; the caller holds s.mu. Errors are kept for wait() to report.
void finishLocked(Submission& s) {
  if (s.done) return;
  const cl_int err = s.events.empty()
                         ? CL_SUCCESS
                         : clWaitForEvents(static_cast<cl_uint>(s.events.size()), s.events.data());
  if (err != CL_SUCCESS) {
    s.error = describeFailure(s, err);
  } else {
    std::vector<std::pair<cl_ulong, cl_ulong>> span(s.timed.size());
    cl_ulong base = 0;
    bool any = false;
    for (size_t i = 0; i < s.timed.size(); ++i) {
      if (!s.timed[i].first) continue;
      span[i] = {profilingTime(s.timed[i].first, CL_PROFILING_COMMAND_START, &s.error),
                 profilingTime(s.timed[i].last, CL_PROFILING_COMMAND_END, &s.error)};
      span[i].second = std::max(span[i].first, span[i].second);
      base = any ? std::min(base, span[i].first) : span[i].first;
      any = true;
    }
    if (s.list && s.error.empty()) {
      std::vector<CommandTiming> out;
      out.reserve(s.timed.size());
      double previousEnd = 0;
      for (size_t i = 0; i < s.timed.size(); ++i) {
        CommandTiming t{s.timed[i].label, previousEnd, previousEnd};
        if (s.timed[i].first) {
          t.startNs = static_cast<double>(span[i].first - base);
          t.endNs = static_cast<double>(span[i].second - base);
        }
        previousEnd = t.endNs;
        out.push_back(std::move(t));
      }
      s.list->timings_ = std::move(out);
    }
  }
  for (cl_event ev : s.events) clReleaseEvent(ev);
  s.events.clear();
  s.temps.clear();
  s.timed.clear();
  s.done = true;
}

OpenCLCommandList::~OpenCLCommandList() {
  if (!submission_) return;
  std::lock_guard lock(submission_->mu);
  finishLocked(*submission_);
  submission_->list = nullptr;
}

const std::string kBuildOptions = "-cl-std=CL1.2";

class OpenCLDevice final : public Device {
 public:
  explicit OpenCLDevice(const BackendOptions& options) {
    const Selection sel = selectDevice(options);
    platform_ = sel.platform;
    device_ = sel.device;
    platformName_ = platformString(platform_, CL_PLATFORM_NAME);
    platformVersion_ = platformString(platform_, CL_PLATFORM_VERSION);
    deviceVersion_ = deviceString(device_, CL_DEVICE_VERSION);
    driverVersion_ = deviceString(device_, CL_DRIVER_VERSION);
    info_.backend = BackendKind::OpenCL;
    info_.deviceName = deviceString(device_, CL_DEVICE_NAME);
    info_.driver = platformName_ + " " + driverVersion_;
    info_.api = deviceVersion_;
    info_.computeUnits = deviceValue<cl_uint>(device_, CL_DEVICE_MAX_COMPUTE_UNITS, 0);
    // USE_HOST_PTR memory is only used in place (no hidden copy) when it is aligned as the
    // device wants; a page satisfies every driver we know of.
    hostAlign_ =
        std::max<size_t>(4096, deviceValue<cl_uint>(device_, CL_DEVICE_MEM_BASE_ADDR_ALIGN, 0) / 8);

    cl_int err = CL_SUCCESS;
    const cl_context_properties props[] = {CL_CONTEXT_PLATFORM,
                                           reinterpret_cast<cl_context_properties>(platform_), 0};
    context_ = ContextHandle(clCreateContext(props, 1, &device_, nullptr, nullptr, &err));
    if (err != CL_SUCCESS)
      throw BackendUnavailable("opencl: clCreateContext on '" + info_.deviceName +
                               "' failed: " + clErrorString(err));
    const auto supported =
        deviceValue<cl_command_queue_properties>(device_, CL_DEVICE_QUEUE_PROPERTIES, 0);
    cl_command_queue_properties qprops = CL_QUEUE_PROFILING_ENABLE;
    if (supported & CL_QUEUE_OUT_OF_ORDER_EXEC_MODE_ENABLE) {
      qprops |= CL_QUEUE_OUT_OF_ORDER_EXEC_MODE_ENABLE;
      outOfOrder_ = true;
    }
    queue_ = QueueHandle(clCreateCommandQueue(context_.get(), device_, qprops, &err));
    if (err != CL_SUCCESS)
      throw BackendUnavailable("opencl: clCreateCommandQueue on '" + info_.deviceName +
                               "' failed: " + clErrorString(err));
  }

  ~OpenCLDevice() override {
    clFinish(queue_.get());
    std::lock_guard lock(subsMu_);
    for (auto& [ticket, s] : subs_) {
      std::lock_guard slock(s->mu);
      finishLocked(*s);
    }
    subs_.clear();
    // Kernels, programs, the queue and the context follow, in reverse member order.
  }

  const DeviceInfo& info() const override { return info_; }

  BufferPtr createBuffer(const BufferDesc& desc) override {
    return std::make_shared<OpenCLBuffer>(desc, id_, context_.get(), queue_.get(), hostAlign_);
  }

  // Host-backed buffers are authoritative in host memory between submissions (see the header),
  // so synchronous transfers on them are plain copies.
  void upload(Buffer& dst, size_t offset, const void* data, size_t bytes) override {
    OpenCLBuffer& b = own(dst);
    checkBufferRange(dst, offset, bytes, "upload");
    if (bytes == 0) return;
    if (!data) throw std::invalid_argument("upload: null data");
    if (b.hostBacked()) {
      std::memcpy(b.host() + offset, data, bytes);
      return;
    }
    check(clEnqueueWriteBuffer(queue_.get(), b.mem(), CL_TRUE, offset, bytes, data, 0, nullptr,
                               nullptr),
          "clEnqueueWriteBuffer", dst.name());
  }

  void download(Buffer& src, size_t offset, void* dst, size_t bytes) override {
    OpenCLBuffer& b = own(src);
    checkBufferRange(src, offset, bytes, "download");
    if (bytes == 0) return;
    if (!dst) throw std::invalid_argument("download: null destination");
    if (b.hostBacked()) {
      std::memcpy(dst, b.host() + offset, bytes);
      return;
    }
    check(clEnqueueReadBuffer(queue_.get(), b.mem(), CL_TRUE, offset, bytes, dst, 0, nullptr,
                              nullptr),
          "clEnqueueReadBuffer", src.name());
  }

  const Kernel& kernel(std::string_view name) override {
    const KernelDesc& d = KernelRegistry::global().get(name);
    ProgramSlot* slot = nullptr;
    {
      std::lock_guard lock(kernelsMu_);
      if (auto it = kernels_.find(name); it != kernels_.end()) return *it->second;
      if (d.openclSource.empty() || d.openclEntry.empty())
        throw DeviceError("opencl: kernel " + d.name + " has no OpenCL implementation");
      auto& s = programs_[d.openclSource.data()];
      if (!s) s = std::make_unique<ProgramSlot>();
      slot = s.get();
    }
    cl_program program = nullptr;
    {
      // Per family, so that families build in parallel and a build runs only once.
      std::lock_guard lock(slot->mu);
      if (!slot->program) slot->program = buildProgram(d.openclSource, familyOf(d.name), d.name);
      program = slot->program.get();
    }
    std::lock_guard lock(kernelsMu_);
    if (auto it = kernels_.find(name); it != kernels_.end()) return *it->second;
    auto k = std::make_unique<OpenCLKernel>(d, id_, createKernel(program, d));
    return *kernels_.emplace(d.name, std::move(k)).first->second;
  }

  std::unique_ptr<CommandList> createCommandList() override {
    return std::make_unique<OpenCLCommandList>(id_);
  }

  SubmitTicket submit(CommandList& list) override {
    auto* l = dynamic_cast<OpenCLCommandList*>(&list);
    if (!l || l->owner_ != id_)
      throw std::invalid_argument("opencl: command list belongs to another device");
    std::lock_guard lock(submitMu_);
    if (l->submitted_)
      throw std::logic_error("opencl: command list submitted twice (record a new list)");
    auto s = std::make_shared<Submission>();
    s->list = l;
    try {
      enqueue(*l, *s);
      check(clFlush(queue_.get()), "clFlush");
    } catch (...) {
      abandon(*s);
      throw;
    }
    l->submitted_ = true;
    l->timings_.clear();
    l->submission_ = s;
    std::lock_guard slock(subsMu_);
    // Records whose list finished them (its destructor ran) need no wait any more.
    for (auto it = subs_.begin(); it != subs_.end();)
      it = it->second->done ? subs_.erase(it) : std::next(it);
    const SubmitTicket t = ++lastTicket_;
    subs_.emplace(t, std::move(s));
    return t;
  }

  void wait(SubmitTicket ticket) override {
    std::shared_ptr<Submission> s;
    {
      std::lock_guard lock(subsMu_);
      if (ticket == 0 || ticket > lastTicket_)
        throw std::invalid_argument("opencl: wait on ticket " + std::to_string(ticket) +
                                    " that was never issued");
      auto it = subs_.find(ticket);
      if (it == subs_.end()) return;
      s = it->second;
    }
    std::string error;
    {
      std::lock_guard lock(s->mu);
      finishLocked(*s);
      if (!s->error.empty() && !s->errorReported) {
        s->errorReported = true;
        error = s->error;
      }
    }
    {
      std::lock_guard lock(subsMu_);
      subs_.erase(ticket);
    }
    if (!error.empty()) throw DeviceError(error);
  }

  bool nativeIndirectDispatch() const override { return false; }

  OpenCLProgramStats stats() const { return {builtFromSource_.load(), loadedFromCache_.load()}; }
  bool outOfOrder() const { return outOfOrder_; }
  void compileForTest(const std::string& source) { buildProgram(source, "test", "a test source"); }

 private:
  struct ProgramSlot {
    std::mutex mu;
    ProgramHandle program;
  };

  // Dependencies of one buffer while a list is enqueued; events are owned by the Submission.
  struct Track {
    std::vector<cl_event> deps;     // what the last barrier on the buffer made later users wait on
    std::vector<cl_event> pending;  // commands that touched it since that barrier
    bool written = false;
  };

  OpenCLBuffer& own(Buffer& b) {
    auto* cb = dynamic_cast<OpenCLBuffer*>(&b);
    if (!cb || cb->owner() != id_)
      throw std::invalid_argument("buffer '" + b.name() + "' belongs to another device");
    return *cb;
  }

  static std::string familyOf(const std::string& kernelName) {
    return kernelName.substr(0, kernelName.find('.'));
  }

  // Runs under submitMu_: kernel arguments are per cl_kernel state and not thread-safe.
  void enqueue(OpenCLCommandList& l, Submission& s) {
    std::unordered_map<OpenCLBuffer*, Track> tracks;
    std::vector<OpenCLBuffer*> hostBuffers;  // in first-use order, for a deterministic pull
    cl_command_queue q = queue_.get();

    auto event = [&](cl_event ev) {
      s.events.push_back(ev);
      return ev;
    };
    auto track = [&](OpenCLBuffer* b) -> Track& {
      auto [it, fresh] = tracks.try_emplace(b);
      if (fresh && b->hostBacked()) {
        // Push the host copy: invalidating skips the device-to-host copy a plain write map
        // would make, and the unmap writes the host memory to the device.
        cl_int err = CL_SUCCESS;
        cl_event mapEv = nullptr, unmapEv = nullptr;
        void* p = clEnqueueMapBuffer(q, b->mem(), CL_FALSE, CL_MAP_WRITE_INVALIDATE_REGION, 0,
                                     b->clSize(), 0, nullptr, &mapEv, &err);
        check(err, "clEnqueueMapBuffer", b->name());
        event(mapEv);
        check(clEnqueueUnmapMemObject(q, b->mem(), p, 1, &mapEv, &unmapEv),
              "clEnqueueUnmapMemObject", b->name());
        it->second.deps.push_back(event(unmapEv));
        hostBuffers.push_back(b);
      }
      return it->second;
    };
    auto waitList = [&](std::initializer_list<OpenCLBuffer*> direct,
                        const std::vector<OpenCLBuffer*>* more = nullptr) {
      std::vector<cl_event> w;
      auto add = [&](OpenCLBuffer* b) {
        for (cl_event e : track(b).deps)
          if (std::find(w.begin(), w.end(), e) == w.end()) w.push_back(e);
      };
      for (OpenCLBuffer* b : direct)
        if (b) add(b);
      if (more)
        for (OpenCLBuffer* b : *more) add(b);
      return w;
    };
    auto touched = [&](cl_event ev, OpenCLBuffer* b, bool writes) {
      Track& t = track(b);
      if (t.pending.empty() || t.pending.back() != ev) t.pending.push_back(ev);
      t.written |= writes;
    };
    auto count = [](const std::vector<cl_event>& w) { return static_cast<cl_uint>(w.size()); };
    auto ptr = [](const std::vector<cl_event>& w) { return w.empty() ? nullptr : w.data(); };
    auto timed = [&](const std::string& label, cl_event first, cl_event last) {
      s.timed.push_back({label, first, last});
    };

    for (const auto& op : l.ops_) {
      switch (op.kind) {
        case OpenCLCommandList::Op::Barrier:
          for (OpenCLBuffer* b : op.buffers) {
            auto it = tracks.find(b);
            // With nothing new since the previous barrier, its dependencies still stand.
            if (it == tracks.end() || it->second.pending.empty()) continue;
            it->second.deps = std::move(it->second.pending);
            it->second.pending.clear();
          }
          break;

        case OpenCLCommandList::Op::Dispatch:
        case OpenCLCommandList::Op::DispatchIndirect: {
          Groups g = op.groups;
          if (op.kind == OpenCLCommandList::Op::DispatchIndirect) {
            // OpenCL has no indirect launch: read the counts once their producers are done.
            const auto w = waitList({op.src});
            IndirectGroups ig{};
            cl_event ev = nullptr;
            check(clEnqueueReadBuffer(q, op.src->mem(), CL_TRUE, op.srcOffset, sizeof ig, &ig,
                                      count(w), ptr(w), &ev),
                  "clEnqueueReadBuffer", "indirect group counts of " + op.label);
            touched(event(ev), op.src, false);
            g = {ig.x, ig.y, ig.z};
          }
          if (g[0] == 0 || g[1] == 0 || g[2] == 0) {
            timed(op.label, nullptr, nullptr);
            break;
          }
          const KernelDesc& d = op.kernel->desc();
          cl_kernel k = op.kernel->handle();
          for (size_t i = 0; i < op.buffers.size(); ++i) {
            cl_mem m = op.buffers[i]->mem();
            check(clSetKernelArg(k, static_cast<cl_uint>(i), sizeof m, &m), "clSetKernelArg",
                  d.name);
          }
          if (!op.bytes.empty())
            check(clSetKernelArg(k, static_cast<cl_uint>(op.buffers.size()), op.bytes.size(),
                                 op.bytes.data()),
                  "clSetKernelArg", d.name);
          size_t global[3], local[3];
          for (int i = 0; i < 3; ++i) {
            local[i] = d.localSize[i];
            global[i] = size_t{g[i]} * d.localSize[i];
          }
          const auto w = waitList({}, &op.buffers);
          cl_event ev = nullptr;
          check(clEnqueueNDRangeKernel(q, k, 3, nullptr, global, local, count(w), ptr(w), &ev),
                "clEnqueueNDRangeKernel", op.label);
          event(ev);
          for (OpenCLBuffer* b : op.buffers) touched(ev, b, true);
          timed(op.label, ev, ev);
          break;
        }

        case OpenCLCommandList::Op::Copy: {
          if (op.size == 0) {
            timed(op.label, nullptr, nullptr);
            break;
          }
          const auto w = waitList({op.src, op.dst});
          const bool overlap = op.src == op.dst && op.srcOffset < op.dstOffset + op.size &&
                               op.dstOffset < op.srcOffset + op.size;
          cl_event first = nullptr, last = nullptr;
          if (!overlap) {
            check(clEnqueueCopyBuffer(q, op.src->mem(), op.dst->mem(), op.srcOffset, op.dstOffset,
                                      op.size, count(w), ptr(w), &first),
                  "clEnqueueCopyBuffer");
            last = event(first);
          } else {
            // CL rejects overlapping copies; go through a scratch buffer for memmove semantics.
            cl_int err = CL_SUCCESS;
            MemHandle tmp(
                clCreateBuffer(context_.get(), CL_MEM_READ_WRITE, op.size, nullptr, &err));
            check(err, "clCreateBuffer", "scratch of an overlapping copy");
            check(clEnqueueCopyBuffer(q, op.src->mem(), tmp.get(), op.srcOffset, 0, op.size,
                                      count(w), ptr(w), &first),
                  "clEnqueueCopyBuffer");
            event(first);
            check(clEnqueueCopyBuffer(q, tmp.get(), op.dst->mem(), 0, op.dstOffset, op.size, 1,
                                      &first, &last),
                  "clEnqueueCopyBuffer");
            event(last);
            s.temps.push_back(std::move(tmp));
          }
          touched(last, op.src, false);
          touched(last, op.dst, true);
          timed(op.label, first, last);
          break;
        }

        case OpenCLCommandList::Op::Upload: {
          if (op.size == 0) {
            timed(op.label, nullptr, nullptr);
            break;
          }
          const auto w = waitList({op.dst});
          cl_event ev = nullptr;
          // The payload lives in the list, which outlives the submission's completion.
          check(clEnqueueWriteBuffer(q, op.dst->mem(), CL_FALSE, op.dstOffset, op.size,
                                     op.bytes.data(), count(w), ptr(w), &ev),
                "clEnqueueWriteBuffer", op.dst->name());
          touched(event(ev), op.dst, true);
          timed(op.label, ev, ev);
          break;
        }

        case OpenCLCommandList::Op::Download: {
          if (op.size == 0) {
            timed(op.label, nullptr, nullptr);
            break;
          }
          const auto w = waitList({op.src});
          cl_event ev = nullptr;
          check(clEnqueueReadBuffer(q, op.src->mem(), CL_FALSE, op.srcOffset, op.size, op.hostDst,
                                    count(w), ptr(w), &ev),
                "clEnqueueReadBuffer", op.src->name());
          touched(event(ev), op.src, false);
          timed(op.label, ev, ev);
          break;
        }

        case OpenCLCommandList::Op::Fill: {
          if (op.size == 0) {
            timed(op.label, nullptr, nullptr);
            break;
          }
          const auto w = waitList({op.dst});
          cl_event ev = nullptr;
          const cl_uint pattern = op.value;
          check(clEnqueueFillBuffer(q, op.dst->mem(), &pattern, sizeof pattern, op.dstOffset,
                                    op.size, count(w), ptr(w), &ev),
                "clEnqueueFillBuffer", op.dst->name());
          touched(event(ev), op.dst, true);
          timed(op.label, ev, ev);
          break;
        }
      }
    }

    // Pull what the list may have written back to host memory, after every command on it.
    for (OpenCLBuffer* b : hostBuffers) {
      Track& t = tracks[b];
      if (!t.written) continue;
      std::vector<cl_event> w = t.deps;
      for (cl_event e : t.pending)
        if (std::find(w.begin(), w.end(), e) == w.end()) w.push_back(e);
      cl_int err = CL_SUCCESS;
      cl_event mapEv = nullptr, unmapEv = nullptr;
      void* p = clEnqueueMapBuffer(q, b->mem(), CL_FALSE, CL_MAP_READ, 0, b->clSize(), count(w),
                                   ptr(w), &mapEv, &err);
      check(err, "clEnqueueMapBuffer", b->name());
      event(mapEv);
      check(clEnqueueUnmapMemObject(q, b->mem(), p, 1, &mapEv, &unmapEv), "clEnqueueUnmapMemObject",
            b->name());
      event(unmapEv);
    }
  }

  // A submission that failed halfway: let what was enqueued finish, then drop it.
  void abandon(Submission& s) {
    clFlush(queue_.get());
    if (!s.events.empty()) clWaitForEvents(static_cast<cl_uint>(s.events.size()), s.events.data());
    for (cl_event ev : s.events) clReleaseEvent(ev);
    s.events.clear();
    s.temps.clear();
    s.timed.clear();
    s.done = true;
  }

  std::string buildLog(cl_program p) const {
    size_t n = 0;
    if (clGetProgramBuildInfo(p, device_, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n) != CL_SUCCESS ||
        n == 0)
      return {};
    std::string log(n, '\0');
    if (clGetProgramBuildInfo(p, device_, CL_PROGRAM_BUILD_LOG, n, log.data(), nullptr) !=
        CL_SUCCESS)
      return {};
    return trimNul(std::move(log));
  }

  std::filesystem::path cacheFile(std::string_view source) const {
    std::string key(source);
    for (const std::string* part : {&kBuildOptions, &info_.deviceName, &deviceVersion_,
                                    &driverVersion_, &platformName_, &platformVersion_}) {
      key += '\0';
      key += *part;
    }
    return cacheDir("opencl") / (hex64(fnv1a64(key)) + ".hgc");
  }

  // The cache is an optimisation: every failure here means "build from source".
  ProgramHandle loadCached(const std::filesystem::path& file) const {
    // Verified before the driver sees it: PoCL reads past the end of a truncated binary.
    const auto bytes = readCacheEntry(file);
    if (!bytes || bytes->empty()) return {};
    const unsigned char* data = bytes->data();
    const size_t size = bytes->size();
    cl_int status = CL_SUCCESS, err = CL_SUCCESS;
    ProgramHandle p(
        clCreateProgramWithBinary(context_.get(), 1, &device_, &size, &data, &status, &err));
    if (err != CL_SUCCESS || status != CL_SUCCESS || !p) return {};
    if (clBuildProgram(p.get(), 1, &device_, kBuildOptions.c_str(), nullptr, nullptr) != CL_SUCCESS)
      return {};
    return p;
  }

  void storeCached(cl_program p, const std::filesystem::path& file) const {
    size_t size = 0;
    if (clGetProgramInfo(p, CL_PROGRAM_BINARY_SIZES, sizeof size, &size, nullptr) != CL_SUCCESS ||
        size == 0)
      return;
    std::vector<unsigned char> binary(size);
    unsigned char* data = binary.data();
    if (clGetProgramInfo(p, CL_PROGRAM_BINARIES, sizeof data, &data, nullptr) != CL_SUCCESS) return;
    writeCacheEntry(file, binary);  // a read-only cache is fine
  }

  ProgramHandle buildProgram(std::string_view source, const std::string& family,
                             const std::string& forKernel) {
    std::filesystem::path file;
    try {
      file = cacheFile(source);
      if (ProgramHandle p = loadCached(file)) {
        ++loadedFromCache_;
        return p;
      }
    } catch (const std::exception&) {
      file.clear();
    }
    const char* text = source.data();
    const size_t length = source.size();
    cl_int err = CL_SUCCESS;
    ProgramHandle p(clCreateProgramWithSource(context_.get(), 1, &text, &length, &err));
    check(err, "clCreateProgramWithSource", family);
    err = clBuildProgram(p.get(), 1, &device_, kBuildOptions.c_str(), nullptr, nullptr);
    if (err != CL_SUCCESS) {
      const std::string log = buildLog(p.get());
      throw DeviceError("opencl: building the program of kernel family '" + family + "' (for " +
                        forKernel + ") on '" + info_.deviceName + "' failed: " +
                        clErrorString(err) + "\nbuild log:\n" + (log.empty() ? "(empty)" : log));
    }
    ++builtFromSource_;
    if (!file.empty()) {
      try {
        storeCached(p.get(), file);
      } catch (const std::exception&) {
      }
    }
    return p;
  }

  // Also checks the source against the registry, whose mismatches would otherwise surface as
  // an obscure enqueue error or as wrong results.
  KernelHandle createKernel(cl_program program, const KernelDesc& d) const {
    cl_int err = CL_SUCCESS;
    KernelHandle k(clCreateKernel(program, d.openclEntry.c_str(), &err));
    check(err, "clCreateKernel", d.name + " (entry " + d.openclEntry + ")");
    cl_uint args = 0;
    check(clGetKernelInfo(k.get(), CL_KERNEL_NUM_ARGS, sizeof args, &args, nullptr),
          "clGetKernelInfo", d.name);
    const cl_uint expected = d.bufferCount + (d.paramBytes ? 1 : 0);
    if (args != expected)
      throw DeviceError("opencl: kernel " + d.name + " (entry " + d.openclEntry + ") takes " +
                        std::to_string(args) + " arguments, but the registry declares " +
                        std::to_string(d.bufferCount) + " buffers and " +
                        (d.paramBytes ? "a parameter block" : "no parameter block"));
    size_t compiled[3] = {0, 0, 0};
    check(clGetKernelWorkGroupInfo(k.get(), device_, CL_KERNEL_COMPILE_WORK_GROUP_SIZE,
                                   sizeof compiled, compiled, nullptr),
          "clGetKernelWorkGroupInfo", d.name);
    const bool declared = compiled[0] || compiled[1] || compiled[2];
    if (declared && (compiled[0] != d.localSize[0] || compiled[1] != d.localSize[1] ||
                     compiled[2] != d.localSize[2]))
      throw DeviceError("opencl: kernel " + d.name + " has reqd_work_group_size(" +
                        std::to_string(compiled[0]) + "," + std::to_string(compiled[1]) + "," +
                        std::to_string(compiled[2]) + ") but the registry says " +
                        std::to_string(d.localSize[0]) + "x" + std::to_string(d.localSize[1]) +
                        "x" + std::to_string(d.localSize[2]));
    size_t maxLocal = 0;
    check(clGetKernelWorkGroupInfo(k.get(), device_, CL_KERNEL_WORK_GROUP_SIZE, sizeof maxLocal,
                                   &maxLocal, nullptr),
          "clGetKernelWorkGroupInfo", d.name);
    const size_t local = size_t{d.localSize[0]} * d.localSize[1] * d.localSize[2];
    if (local > maxLocal)
      throw DeviceError("opencl: kernel " + d.name + " needs " + std::to_string(local) +
                        " work-items per group; '" + info_.deviceName + "' allows " +
                        std::to_string(maxLocal));
    return k;
  }

  const DeviceId id_ = nextDeviceId++;
  cl_platform_id platform_ = nullptr;
  cl_device_id device_ = nullptr;
  std::string platformName_, platformVersion_, deviceVersion_, driverVersion_;
  DeviceInfo info_;
  size_t hostAlign_ = 4096;
  bool outOfOrder_ = false;

  ContextHandle context_;
  QueueHandle queue_;

  std::mutex kernelsMu_;
  std::map<const char*, std::unique_ptr<ProgramSlot>> programs_;  // by the family's source
  std::map<std::string, std::unique_ptr<OpenCLKernel>, std::less<>> kernels_;
  std::atomic<int> builtFromSource_{0}, loadedFromCache_{0};

  std::mutex submitMu_;
  std::mutex subsMu_;
  std::map<SubmitTicket, std::shared_ptr<Submission>> subs_;
  SubmitTicket lastTicket_ = 0;
};

OpenCLDevice& openclDevice(Device& device) {
  auto* d = dynamic_cast<OpenCLDevice*>(&device);
  if (!d) throw std::invalid_argument("not an OpenCL device");
  return *d;
}

}  // namespace

std::unique_ptr<Device> createOpenCLDevice(const BackendOptions& options) {
  return std::make_unique<OpenCLDevice>(options);
}

OpenCLProgramStats openclProgramStats(Device& device) { return openclDevice(device).stats(); }

bool openclOutOfOrderQueue(Device& device) { return openclDevice(device).outOfOrder(); }

void openclCompileForTest(Device& device, const std::string& source) {
  openclDevice(device).compileForTest(source);
}

}  // namespace hg

// The module's entry points, found by createDevice() with dlsym.
HG_BACKEND_MODULE(opencl, hg::createOpenCLDevice)
