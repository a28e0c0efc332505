#include "tests/test_support.h"

#include <cstdlib>
#include <stdexcept>
#include <map>
#include <mutex>
#include <sstream>

namespace hg::test {

bool backendRequired(BackendKind kind) {
  const char* env = std::getenv("HULLGRAPH_REQUIRE_BACKENDS");
  if (!env) return false;
  std::stringstream ss(env);
  std::string item;
  while (std::getline(ss, item, ','))
    if (item == backendName(kind)) return true;
  return false;
}

Device* sharedDevice(BackendKind kind, std::string* whyNot) {
  struct Slot {
    std::unique_ptr<Device> device;
    std::string reason;
    bool tried = false;
  };
  static std::mutex mu;
  static std::map<BackendKind, Slot> slots;
  std::lock_guard lock(mu);
  Slot& s = slots[kind];
  if (!s.tried) {
    s.tried = true;
    BackendOptions opt;
    opt.vulkanValidation = true;
    try {
      s.device = createDevice(kind, opt);
    } catch (const std::exception& e) {
      s.reason = e.what();
    }
  }
  if (!s.device && whyNot) *whyNot = s.reason;
  return s.device.get();
}

std::string backendParamName(const testing::TestParamInfo<BackendKind>& info) {
  return std::string(backendName(info.param));
}

void BackendTest::SetUp() {
  std::string why;
  device_ = sharedDevice(GetParam(), &why);
  if (!device_) {
    if (backendRequired(GetParam())) FAIL() << "required backend unavailable: " << why;
    GTEST_SKIP() << "backend unavailable: " << why;
  }
  messagesBefore_ = device_->debugMessages().size();
}

void BackendTest::TearDown() {
  if (!device_) return;
  auto messages = device_->debugMessages();
  for (size_t i = messagesBefore_; i < messages.size(); ++i)
    ADD_FAILURE() << "device debug/validation message: " << messages[i];
}

ScopedEnv::ScopedEnv(const char* name, const std::string& value) : name_(name) {
  if (const char* old = std::getenv(name)) old_ = old;
  ::setenv(name, value.c_str(), 1);
}

ScopedEnv::~ScopedEnv() {
  if (old_)
    ::setenv(name_.c_str(), old_->c_str(), 1);
  else
    ::unsetenv(name_.c_str());
}

TempDir::TempDir() {
  std::string t = (std::filesystem::temp_directory_path() / "hullgraph-test-XXXXXX").string();
  if (!mkdtemp(t.data())) throw std::runtime_error("mkdtemp failed");
  path_ = t;
}

TempDir::~TempDir() {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
  for (auto& e : fs::recursive_directory_iterator(path_, ec))
    fs::permissions(e.path(), fs::perms::owner_all, fs::perm_options::add, ec);
  fs::remove_all(path_, ec);
}

}  // namespace hg::test
