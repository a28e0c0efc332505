// The kernel cache's entry format: nothing but a whole, unchanged payload comes back out.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "engine/disk_cache.h"
#include "tests/test_support.h"

namespace hg {
namespace {

namespace fs = std::filesystem;

std::vector<unsigned char> payload(size_t n) {
  std::vector<unsigned char> p(n);
  for (size_t i = 0; i < n; ++i) p[i] = static_cast<unsigned char>(i * 131 + 7);
  return p;
}

TEST(DiskCache, EntryRoundTripsAndRejectsEveryTruncationAndFlip) {
  const auto p = payload(300);
  const auto entry = sealCacheEntry(p);
  ASSERT_EQ(entry.size(), kCacheHeaderBytes + p.size());
  auto back = openCacheEntry(entry);
  ASSERT_TRUE(back);
  EXPECT_TRUE(std::equal(back->begin(), back->end(), p.begin(), p.end()));
  for (size_t n = 0; n < entry.size(); ++n)
    EXPECT_FALSE(openCacheEntry(std::span(entry.data(), n))) << "truncated to " << n;
  auto padded = entry;
  padded.push_back(0);
  EXPECT_FALSE(openCacheEntry(padded));
  for (size_t byte = 0; byte < entry.size(); byte += 7) {
    auto flipped = entry;
    flipped[byte] ^= 0x10;
    std::string why;
    EXPECT_FALSE(openCacheEntry(flipped, &why)) << "bit flipped in byte " << byte;
    EXPECT_FALSE(why.empty());
  }
  EXPECT_TRUE(openCacheEntry(sealCacheEntry({})));
}

TEST(DiskCache, BadFileIsRemovedWithOneWarningAndAFifoDoesNotBlock) {
  test::TempDir dir;
  const fs::path f = dir.path() / "x.hgc";
  EXPECT_FALSE(readCacheEntry(f));  // absent: silent
  const auto p = payload(1000);
  ASSERT_TRUE(writeCacheEntry(f, p));
  ASSERT_TRUE(readCacheEntry(f));
  EXPECT_EQ(*readCacheEntry(f), p);

  fs::resize_file(f, 600);
  testing::internal::CaptureStderr();
  EXPECT_FALSE(readCacheEntry(f));
  std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("truncated"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(f));

  ASSERT_EQ(::mkfifo(f.c_str(), 0600), 0);
  const auto t0 = std::chrono::steady_clock::now();
  testing::internal::CaptureStderr();
  EXPECT_FALSE(readCacheEntry(f));
  err = testing::internal::GetCapturedStderr();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  EXPECT_NE(err.find("not a readable regular file"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(fs::symlink_status(f)));

  fs::create_directory(f);  // a folder where the entry should be
  testing::internal::CaptureStderr();
  EXPECT_FALSE(readCacheEntry(f));
  testing::internal::GetCapturedStderr();
}

}  // namespace
}  // namespace hg
