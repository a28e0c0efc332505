#include "host/conformance/fault_injection.h"

#include <map>
#include <mutex>

namespace hg {
namespace {

// One bit flipped in the middle, where an off-by-one in a kernel would also land, and one at the
// start: a read-back sized for more than the result holds (the octree's tree, read back up to
// an estimate of its extent) has its middle past the words that count.
void corruptBytes(unsigned char* p, size_t n) {
  p[n / 2] ^= 0x10;
  if (n / 2 != 0) p[0] ^= 0x10;
}

class CorruptingList final : public CommandList {
 public:
  explicit CorruptingList(std::unique_ptr<CommandList> inner) : inner_(std::move(inner)) {}
  void dispatch(const Kernel& k, Groups g, std::span<Buffer* const> b, const void* p, size_t n,
                std::string_view label) override {
    inner_->dispatch(k, g, b, p, n, label);
    ++commands_;
  }
  void dispatchIndirect(const Kernel& k, Buffer& a, size_t o, std::span<Buffer* const> b,
                        const void* p, size_t n, std::string_view label) override {
    inner_->dispatchIndirect(k, a, o, b, p, n, label);
    ++commands_;
  }
  void barrier(std::span<const BufferBarrier> b) override { inner_->barrier(b); }
  void copy(Buffer& s, size_t so, Buffer& d, size_t doff, size_t n) override {
    inner_->copy(s, so, d, doff, n);
    ++commands_;
  }
  void upload(Buffer& d, size_t o, const void* data, size_t n) override {
    inner_->upload(d, o, data, n);
    ++commands_;
  }
  void download(Buffer& s, size_t o, void* dst, size_t n) override {
    inner_->download(s, o, dst, n);
    ++commands_;
    if (n) downloads_.push_back({static_cast<unsigned char*>(dst), n});
  }
  void fill(Buffer& d, size_t o, size_t n, uint32_t v) override {
    inner_->fill(d, o, n, v);
    ++commands_;
  }
  std::vector<CommandTiming> timings() const override { return inner_->timings(); }

  void corrupt() {
    for (auto [p, n] : downloads_) corruptBytes(p, n);
  }
  CommandList& inner() { return *inner_; }

 private:
  std::unique_ptr<CommandList> inner_;
  std::vector<std::pair<unsigned char*, size_t>> downloads_;
};

class CorruptingDevice final : public Device {
 public:
  explicit CorruptingDevice(Device& inner) : inner_(inner) {}
  const DeviceInfo& info() const override { return inner_.info(); }
  // Results must reach the host through download() to be corrupted: hostMemory() is false, so
  // nothing is read in place, and a buffer asked for as host-visible is made device-local so
  // that no read could bypass the fault.
  BufferPtr createBuffer(const BufferDesc& d) override {
    BufferDesc desc = d;
    if (desc.usage == BufferUsage::HostVisible) desc.usage = BufferUsage::DeviceLocal;
    return inner_.createBuffer(desc);
  }
  void upload(Buffer& b, size_t o, const void* d, size_t n) override { inner_.upload(b, o, d, n); }
  void download(Buffer& b, size_t o, void* d, size_t n) override {
    inner_.download(b, o, d, n);
    if (n) corruptBytes(static_cast<unsigned char*>(d), n);
  }
  const Kernel& kernel(std::string_view name) override { return inner_.kernel(name); }
  std::unique_ptr<CommandList> createCommandList() override {
    return std::make_unique<CorruptingList>(inner_.createCommandList());
  }
  SubmitTicket submit(CommandList& list) override {
    auto& cl = static_cast<CorruptingList&>(list);
    const SubmitTicket t = inner_.submit(cl.inner());
    std::lock_guard lock(mu_);
    pending_[t] = &cl;
    return t;
  }
  void wait(SubmitTicket t) override {
    inner_.wait(t);
    std::lock_guard lock(mu_);
    if (auto it = pending_.find(t); it != pending_.end()) {
      it->second->corrupt();
      pending_.erase(it);
    }
  }
  bool nativeIndirectDispatch() const override { return inner_.nativeIndirectDispatch(); }
  std::vector<std::string> debugMessages() const override { return inner_.debugMessages(); }

 private:
  Device& inner_;
  std::mutex mu_;
  std::map<SubmitTicket, CorruptingList*> pending_;
};

}  // namespace

std::unique_ptr<Device> makeCorruptingDevice(Device& inner) {
  return std::make_unique<CorruptingDevice>(inner);
}

}  // namespace hg
