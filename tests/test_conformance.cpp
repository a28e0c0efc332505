// The conformance suite: every kernel family on every backend against the CPU reference
// (`ctest -L conformance`), and the proof that the harness fails when a backend is wrong.
#include <gtest/gtest.h>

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

TEST(ConformanceHarness, CatchesAWrongResult) {
  Device* cpu = test::sharedDevice(BackendKind::Cpu);
  ASSERT_NE(cpu, nullptr);
  auto faulty = makeCorruptingDevice(*cpu);
  const auto results = runConformance(*faulty);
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
