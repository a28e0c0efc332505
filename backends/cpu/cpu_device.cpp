#include "backends/cpu/cpu_device.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <new>
#include <stdexcept>
#include <thread>

#include "engine/error.h"

namespace hg {
namespace {

inline void cpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}

class CpuBuffer final : public Buffer {
 public:
  // Zeroed by calloc: a large buffer comes from fresh zero pages, so creating one costs no pass
  // over its memory (a pool grown for an octree of millions of nodes is mostly untouched).
  explicit CpuBuffer(const BufferDesc& desc) : Buffer(desc), raw_(std::calloc(std::max<size_t>(desc.size, 1) + 64, 1)) {
    if (!raw_) throw std::bad_alloc();
    const auto a = reinterpret_cast<uintptr_t>(raw_);
    data_ = reinterpret_cast<unsigned char*>((a + 63) & ~uintptr_t(63));
  }
  ~CpuBuffer() override { std::free(raw_); }
  CpuBuffer(const CpuBuffer&) = delete;
  CpuBuffer& operator=(const CpuBuffer&) = delete;
  void* mapped() override { return usage() == BufferUsage::DeviceLocal ? nullptr : data_; }
  unsigned char* data() { return data_; }

 private:
  void* raw_;
  unsigned char* data_;
};

CpuBuffer& cpuBuffer(Buffer& b) {
  auto* cb = dynamic_cast<CpuBuffer*>(&b);
  if (!cb) throw std::invalid_argument("buffer '" + b.name() + "' belongs to another device");
  return *cb;
}

class CpuKernel final : public Kernel {
 public:
  explicit CpuKernel(const KernelDesc& d)
      : Kernel(d), fn(d.cpuFast ? d.cpuFast : d.cpuReference) {}
  CpuKernelFn fn;
};

// Runs fn(begin, end) over pieces of [0, n) on every thread. Worker threads stay alive for the
// device's lifetime; the submitting thread works on pieces too.
class ThreadPool {
 public:
  explicit ThreadPool(unsigned threads) {
    for (unsigned i = 1; i < threads; ++i) workers_.emplace_back([this, i] { loop(i); });
  }
  ~ThreadPool() {
    {
      std::lock_guard lock(mu_);
      stop_ = true;
      published_.store(~0ull, std::memory_order_release);
    }
    cv_.notify_all();
    for (auto& t : workers_) t.join();
  }
  unsigned size() const { return static_cast<unsigned>(workers_.size()) + 1; }

  void parallelFor(uint32_t n, const std::function<void(uint32_t, uint32_t)>& fn) {
    const unsigned threads = std::min<uint32_t>(size(), n);
    if (threads <= 1) {
      if (n) fn(0, n);
      return;
    }
    {
      std::lock_guard lock(mu_);
      job_ = &fn;
      n_ = n;
      pieces_ = std::min<uint32_t>(n, threads * kPiecesPerThread);
      next_.store(0, std::memory_order_relaxed);
      active_ = threads;
      pending_ = threads - 1;
      error_ = nullptr;
      ++generation_;
      published_.store(generation_, std::memory_order_release);
    }
    cv_.notify_all();
    std::exception_ptr mine;
    try {
      runPieces(fn);
    } catch (...) {
      mine = std::current_exception();
    }
    std::unique_lock lock(mu_);
    done_.wait(lock, [&] { return pending_ == 0; });
    job_ = nullptr;
    if (mine) std::rethrow_exception(mine);
    if (error_) std::rethrow_exception(error_);
  }

 private:
  // Work is claimed in pieces rather than one chunk per thread: invocations can differ in cost
  // by orders of magnitude (an octree node that is checked against eight cameras beside one that
  // is only copied), and a thread that finishes early takes the next piece.
  static constexpr uint32_t kPiecesPerThread = 16;
  void runPieces(const std::function<void(uint32_t, uint32_t)>& fn) {
    for (uint32_t p; (p = next_.fetch_add(1, std::memory_order_relaxed)) < pieces_;)
      fn(uint32_t(uint64_t(n_) * p / pieces_), uint32_t(uint64_t(n_) * (p + 1) / pieces_));
  }
  void loop(unsigned index) {
    uint64_t seen = 0;
    for (;;) {
      // Dispatches come in bursts (one per pyramid level); spinning briefly before sleeping
      // saves a wake-up per dispatch, which costs more than the small dispatches themselves.
      for (int spin = 0; spin < 20000 && published_.load(std::memory_order_acquire) == seen; ++spin)
        cpuRelax();
      std::unique_lock lock(mu_);
      cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      if (index >= active_) continue;
      const auto* fn = job_;
      lock.unlock();
      std::exception_ptr err;
      try {
        runPieces(*fn);
      } catch (...) {
        err = std::current_exception();
      }
      lock.lock();
      if (err && !error_) error_ = err;
      if (--pending_ == 0) done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable cv_, done_;
  const std::function<void(uint32_t, uint32_t)>* job_ = nullptr;
  uint32_t n_ = 0, pieces_ = 0;
  std::atomic<uint32_t> next_{0};
  unsigned active_ = 0, pending_ = 0;
  uint64_t generation_ = 0;
  std::atomic<uint64_t> published_{0};
  bool stop_ = false;
  std::exception_ptr error_;
};

using Clock = std::chrono::steady_clock;

class CpuCommandList final : public CommandList {
 public:
  explicit CpuCommandList(ThreadPool& pool) : pool_(pool) {}

  void dispatch(const Kernel& kernel, Groups groups, std::span<Buffer* const> buffers,
                const void* params, size_t paramBytes, std::string_view label) override {
    auto views = bind(kernel, buffers, params, paramBytes);
    std::vector<unsigned char> p(static_cast<const unsigned char*>(params),
                                 static_cast<const unsigned char*>(params) + paramBytes);
    const auto& k = static_cast<const CpuKernel&>(kernel);
    record(label.empty() ? kernel.desc().name : std::string(label),
           [this, &k, groups, views = std::move(views), p = std::move(p)] {
             run(k, groups, views, p);
           });
  }

  void dispatchIndirect(const Kernel& kernel, Buffer& args, size_t offset,
                        std::span<Buffer* const> buffers, const void* params, size_t paramBytes,
                        std::string_view label) override {
    checkBufferRange(args, offset, sizeof(IndirectGroups), "dispatchIndirect");
    auto views = bind(kernel, buffers, params, paramBytes);
    std::vector<unsigned char> p(static_cast<const unsigned char*>(params),
                                 static_cast<const unsigned char*>(params) + paramBytes);
    const auto& k = static_cast<const CpuKernel&>(kernel);
    unsigned char* a = cpuBuffer(args).data() + offset;
    record(label.empty() ? kernel.desc().name : std::string(label),
           [this, &k, a, views = std::move(views), p = std::move(p)] {
             IndirectGroups g;
             std::memcpy(&g, a, sizeof g);
             run(k, {g.x, g.y, g.z}, views, p);
           });
  }

  void barrier(std::span<const BufferBarrier> barriers) override {
    // Commands run one after another, so every barrier already holds; only validate.
    for (const auto& b : barriers) cpuBuffer(*b.buffer);
  }

  void copy(Buffer& src, size_t srcOffset, Buffer& dst, size_t dstOffset, size_t bytes) override {
    checkBufferRange(src, srcOffset, bytes, "copy source");
    checkBufferRange(dst, dstOffset, bytes, "copy destination");
    unsigned char* s = cpuBuffer(src).data() + srcOffset;
    unsigned char* d = cpuBuffer(dst).data() + dstOffset;
    record("copy", [s, d, bytes] { std::memmove(d, s, bytes); });
  }

  void upload(Buffer& dst, size_t offset, const void* data, size_t bytes) override {
    checkBufferRange(dst, offset, bytes, "upload");
    unsigned char* d = cpuBuffer(dst).data() + offset;
    std::vector<unsigned char> copy(static_cast<const unsigned char*>(data),
                                    static_cast<const unsigned char*>(data) + bytes);
    record("upload", [this, d, copy = std::move(copy)] { parallelCopy(d, copy.data(), copy.size()); });
  }

  void download(Buffer& src, size_t offset, void* dst, size_t bytes) override {
    checkBufferRange(src, offset, bytes, "download");
    unsigned char* s = cpuBuffer(src).data() + offset;
    // One thread: the host thread that waits is the one that reads the result next.
    record("download", [s, dst, bytes] { std::memcpy(dst, s, bytes); });
  }

  void fill(Buffer& dst, size_t offset, size_t bytes, uint32_t value) override {
    checkFillRange(dst, offset, bytes);
    unsigned char* d = cpuBuffer(dst).data() + offset;
    record("fill", [d, bytes, value] {
      for (size_t i = 0; i < bytes; i += 4) std::memcpy(d + i, &value, 4);
    });
  }

  std::vector<CommandTiming> timings() const override { return timings_; }

  bool submitted = false;

  void execute() {
    timings_.clear();
    const auto t0 = Clock::now();
    for (auto& [label, op] : ops_) {
      const auto a = Clock::now();
      op();
      const auto b = Clock::now();
      timings_.push_back({label, std::chrono::duration<double, std::nano>(a - t0).count(),
                          std::chrono::duration<double, std::nano>(b - t0).count()});
    }
  }

 private:
  std::vector<CpuBufferView> bind(const Kernel& kernel, std::span<Buffer* const> buffers,
                                  const void* params, size_t paramBytes) {
    checkDispatchArgs(kernel.desc(), buffers, params, paramBytes);
    std::vector<CpuBufferView> views;
    for (Buffer* b : buffers) views.push_back({cpuBuffer(*b).data(), b->size()});
    return views;
  }

  void run(const CpuKernel& k, Groups groups, const std::vector<CpuBufferView>& views,
           const std::vector<unsigned char>& params) {
    const uint64_t total = uint64_t(groups[0]) * groups[1] * groups[2];
    if (total == 0) return;
    if (total > UINT32_MAX) throw std::invalid_argument(k.desc().name + ": too many workgroups");
    CpuKernelArgs base;
    base.groups = groups;
    base.localSize = k.desc().localSize;
    base.buffers = views;
    base.params = params.data();
    // Fanning out costs a few microseconds; below this many invocations one thread wins (unless
    // the kernel says its invocations are heavier).
    constexpr uint64_t kMinParallelInvocations = 8192;
    const uint64_t invocations =
        total * k.desc().localSize[0] * k.desc().localSize[1] * k.desc().localSize[2];
    const uint64_t from = k.desc().cpuParallelFrom ? k.desc().cpuParallelFrom : kMinParallelInvocations;
    if (invocations < from || total < 2) {
      CpuKernelArgs a = base;
      a.groupBegin = 0;
      a.groupEnd = static_cast<uint32_t>(total);
      k.fn(a);
      return;
    }
    pool_.parallelFor(static_cast<uint32_t>(total), [&](uint32_t begin, uint32_t end) {
      CpuKernelArgs a = base;
      a.groupBegin = begin;
      a.groupEnd = end;
      k.fn(a);
    });
  }

  void record(std::string label, std::function<void()> op) {
    ops_.emplace_back(std::move(label), std::move(op));
    ++commands_;
  }

  // Large uploads are split like dispatches: each thread then copies the part of a buffer that
  // it will also process, so the bytes are already in its core's cache (moving cache lines
  // between cores costs more than the copy on machines whose cores share no cache).
  void parallelCopy(unsigned char* d, const unsigned char* s, size_t bytes) {
    constexpr size_t kChunk = 64 << 10;
    if (bytes < 4 * kChunk) {
      std::memcpy(d, s, bytes);
      return;
    }
    const auto chunks = static_cast<uint32_t>((bytes + kChunk - 1) / kChunk);
    pool_.parallelFor(chunks, [&](uint32_t begin, uint32_t end) {
      const size_t from = size_t(begin) * kChunk, to = std::min(bytes, size_t(end) * kChunk);
      std::memcpy(d + from, s + from, to - from);
    });
  }

  ThreadPool& pool_;
  std::vector<std::pair<std::string, std::function<void()>>> ops_;
  std::vector<CommandTiming> timings_;
};

// Submissions run in order on one queue thread, so submit() returns at once like a GPU queue.
class CpuDevice final : public Device {
 public:
  explicit CpuDevice(unsigned threads) : pool_(threads) {
    info_.backend = BackendKind::Cpu;
    info_.deviceName = "host CPU (" + std::to_string(pool_.size()) + " threads)";
    info_.driver = "hullgraph reference kernels";
    info_.api = "C++20";
    info_.computeUnits = pool_.size();
    queue_ = std::thread([this] { queueLoop(); });
  }
  ~CpuDevice() override {
    {
      std::lock_guard lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    queue_.join();
  }

  const DeviceInfo& info() const override { return info_; }

  BufferPtr createBuffer(const BufferDesc& desc) override {
    return std::make_shared<CpuBuffer>(desc);
  }
  void upload(Buffer& dst, size_t offset, const void* data, size_t bytes) override {
    checkBufferRange(dst, offset, bytes, "upload");
    std::memcpy(cpuBuffer(dst).data() + offset, data, bytes);
  }
  void download(Buffer& src, size_t offset, void* dst, size_t bytes) override {
    checkBufferRange(src, offset, bytes, "download");
    std::memcpy(dst, cpuBuffer(src).data() + offset, bytes);
  }

  const Kernel& kernel(std::string_view name) override {
    std::lock_guard lock(kernelsMu_);
    auto it = kernels_.find(name);
    if (it != kernels_.end()) return *it->second;
    const KernelDesc& d = KernelRegistry::global().get(name);
    return *kernels_.emplace(d.name, std::make_unique<CpuKernel>(d)).first->second;
  }

  std::unique_ptr<CommandList> createCommandList() override {
    return std::make_unique<CpuCommandList>(pool_);
  }

  SubmitTicket submit(CommandList& list) override {
    auto* cl = dynamic_cast<CpuCommandList*>(&list);
    if (!cl) throw std::invalid_argument("command list belongs to another device");
    // Same rule as the GPU backends: a list is recorded once and submitted once.
    if (cl->submitted) throw std::logic_error("command list submitted twice");
    cl->submitted = true;
    std::lock_guard lock(mu_);
    const SubmitTicket t = ++submitted_;
    pending_.push_back({t, cl});
    cv_.notify_all();
    return t;
  }

  void wait(SubmitTicket ticket) override {
    std::unique_lock lock(mu_);
    // Waiting on work the queue thread has not started: run it here instead of paying two
    // thread hand-offs. Only the front of the queue, and only while nothing runs, so
    // submissions still execute one at a time in order.
    while (completed_ < ticket && !running_ && !pending_.empty() && pending_.front().first <= ticket) {
      auto [t, list] = pending_.front();
      pending_.pop_front();
      running_ = true;
      lock.unlock();
      runOne(t, list);
      lock.lock();
    }
    doneCv_.wait(lock, [&] { return completed_ >= ticket; });
    auto it = errors_.find(ticket);
    if (it != errors_.end()) {
      auto err = it->second;
      errors_.erase(it);
      std::rethrow_exception(err);
    }
  }

  void submitAndWait(CommandList& list) override {
    auto* cl = dynamic_cast<CpuCommandList*>(&list);
    if (!cl) throw std::invalid_argument("command list belongs to another device");
    if (cl->submitted) throw std::logic_error("command list submitted twice");
    cl->submitted = true;
    std::unique_lock lock(mu_);
    // Earlier submissions first, so the order of execution is still the order of submission.
    doneCv_.wait(lock, [&] { return pending_.empty() && !running_; });
    const SubmitTicket t = ++submitted_;
    running_ = true;
    lock.unlock();
    runOne(t, cl);
    wait(t);  // rethrows the list's error, if any
  }

  bool nativeIndirectDispatch() const override { return true; }
  bool hostMemory() const override { return true; }

 private:
  void queueLoop() {
    for (;;) {
      std::unique_lock lock(mu_);
      cv_.wait(lock, [&] { return stop_ || (!pending_.empty() && !running_); });
      if (pending_.empty()) return;
      auto [ticket, list] = pending_.front();
      pending_.pop_front();
      running_ = true;
      lock.unlock();
      runOne(ticket, list);
    }
  }

  void runOne(SubmitTicket ticket, CpuCommandList* list) {
    std::exception_ptr err;
    try {
      list->execute();
    } catch (...) {
      err = std::current_exception();
    }
    std::lock_guard lock(mu_);
    if (err) errors_[ticket] = err;
    completed_ = ticket;
    running_ = false;
    doneCv_.notify_all();
    cv_.notify_all();
  }

  DeviceInfo info_;
  ThreadPool pool_;
  std::mutex kernelsMu_;
  std::map<std::string, std::unique_ptr<CpuKernel>, std::less<>> kernels_;

  std::mutex mu_;
  std::condition_variable cv_, doneCv_;
  std::deque<std::pair<SubmitTicket, CpuCommandList*>> pending_;
  std::map<SubmitTicket, std::exception_ptr> errors_;
  SubmitTicket submitted_ = 0, completed_ = 0;
  bool running_ = false;
  bool stop_ = false;
  std::thread queue_;
};

}  // namespace

std::unique_ptr<Device> createCpuDevice(const BackendOptions& options) {
  unsigned threads = options.cpuThreads;
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  return std::make_unique<CpuDevice>(threads);
}

}  // namespace hg
