// The conformance suite: every kernel family on every backend against the CPU reference
// (`ctest -L conformance`), and the proof that the harness fails when a backend is wrong.
#include <gtest/gtest.h>

#include <set>

#include "host/conformance/conformance.h"
#include "host/conformance/fault_injection.h"
#include "tests/test_support.h"

namespace hg {
namespace {

struct Param {
  BackendKind backend;
  std::string family;
};

void PrintTo(const Param& p, std::ostream* os) { *os << backendName(p.backend) << "/" << p.family; }

class Conformance : public testing::TestWithParam<Param> {};

TEST_P(Conformance, FamilyMatchesReference) {
  std::string why;
  Device* dev = test::sharedDevice(GetParam().backend, &why);
  if (!dev) {
    if (test::backendRequired(GetParam().backend)) FAIL() << "required backend unavailable: " << why;
    GTEST_SKIP() << why;
  }
  const auto results = runConformance(*dev, GetParam().family);
  ASSERT_FALSE(results.empty());
  for (const auto& r : results) EXPECT_TRUE(r.passed) << r.family << " " << r.name << ": " << r.detail;
}

std::vector<Param> allParams() {
  std::vector<Param> out;
  for (BackendKind b : kAllBackends)
    for (const auto& f : conformanceFamilies()) out.push_back({b, f});
  return out;
}

INSTANTIATE_TEST_SUITE_P(AllBackends, Conformance, testing::ValuesIn(allParams()),
                         [](const testing::TestParamInfo<Param>& i) {
                           return std::string(backendName(i.param.backend)) + "_" + i.param.family;
                         });

// Forwards to a device and records every kernel a case asks it to prepare.
class KernelRecorder final : public Device {
 public:
  explicit KernelRecorder(Device& inner) : inner_(inner) {}
  const DeviceInfo& info() const override { return inner_.info(); }
  BufferPtr createBuffer(const BufferDesc& d) override { return inner_.createBuffer(d); }
  void upload(Buffer& b, size_t o, const void* d, size_t n) override { inner_.upload(b, o, d, n); }
  void download(Buffer& b, size_t o, void* d, size_t n) override { inner_.download(b, o, d, n); }
  const Kernel& kernel(std::string_view name) override {
    used.insert(std::string(name));
    return inner_.kernel(name);
  }
  std::unique_ptr<CommandList> createCommandList() override { return inner_.createCommandList(); }
  SubmitTicket submit(CommandList& list) override { return inner_.submit(list); }
  void wait(SubmitTicket t) override { inner_.wait(t); }
  bool nativeIndirectDispatch() const override { return inner_.nativeIndirectDispatch(); }
  std::set<std::string> used;

 private:
  Device& inner_;
};

TEST(ConformanceHarness, CatchesAWrongResultAndCoversEveryKernel) {
  Device* cpu = test::sharedDevice(BackendKind::Cpu);
  ASSERT_NE(cpu, nullptr);
  KernelRecorder recorder(*cpu);
  auto faulty = makeCorruptingDevice(recorder);
  const auto results = runConformance(*faulty);
  // Every registered kernel is run by some case: a kernel added without one fails here.
  for (const std::string& name : KernelRegistry::global().names())
    EXPECT_TRUE(recorder.used.count(name)) << name << " is registered but no conformance case runs it";
  size_t failed = 0;
  for (const auto& r : results) {
    if (r.passed) continue;
    ++failed;
    EXPECT_NE(r.detail.find("differ"), std::string::npos) << r.name << ": " << r.detail;
  }
  // Every case that downloads data must notice; the empty dispatch downloads nothing.
  EXPECT_EQ(failed, results.size() - 1);
  // The same harness on the honest device passes, so the failures come from the corruption.
  for (const auto& r : runConformance(*cpu, "quadtree")) EXPECT_TRUE(r.passed) << r.name;
}

TEST(ConformanceHarness, ReportsTheFirstMismatchLocation) {
  std::vector<uint32_t> want{1, 2, 3, 4}, got{1, 2, 7, 4};
  const std::string d = firstMismatch(got, want, [](size_t i) { return "slot " + std::to_string(i); });
  EXPECT_NE(d.find("1 of 4 words differ"), std::string::npos) << d;
  EXPECT_NE(d.find("slot 2"), std::string::npos) << d;
  EXPECT_EQ(firstMismatch(want, want, [](size_t) { return std::string(); }), "");
}

}  // namespace
}  // namespace hg
