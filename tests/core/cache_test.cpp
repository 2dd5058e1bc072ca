#include <gtest/gtest.h>

#include <fstream>
#include <vector>

#include "core/cache.hpp"
#include "test_paths.hpp"

using namespace talkhead;

TEST(Cache, RoundTripAndMiss) {
  Cache cache(test::temp_dir("cache") / "entries");
  EXPECT_FALSE(cache.get("k1"));
  cache.put("k1", std::string("bytes\0with nul\n", 15));
  auto got = cache.get("k1");
  ASSERT_TRUE(got);
  EXPECT_EQ(*got, std::string("bytes\0with nul\n", 15));
  EXPECT_FALSE(cache.get("k2"));
  cache.put("multi\nline key", "x");
  EXPECT_EQ(*cache.get("multi\nline key"), "x");
}

TEST(Cache, CorruptEntryIsDroppedNotUsed) {
  auto dir = test::temp_dir("cache-corrupt");
  Cache cache(dir);
  cache.put("key", "0123456789");
  std::filesystem::path entry;
  for (const auto& e : std::filesystem::directory_iterator(dir)) entry = e.path();
  ASSERT_FALSE(entry.empty());
  std::string text;
  {
    std::ifstream in(entry, std::ios::binary);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  text[text.size() - 3] = 'X';  // same size, wrong checksum
  std::ofstream(entry, std::ios::binary) << text;
  EXPECT_FALSE(cache.get("key"));
  EXPECT_FALSE(std::filesystem::exists(entry));
  cache.put("key", "0123456789");
  std::filesystem::resize_file(entry, std::filesystem::file_size(entry) - 4);  // torn write
  EXPECT_FALSE(cache.get("key"));
}

TEST(Cache, DisabledCacheStoresNothing) {
  Cache off;
  EXPECT_FALSE(off.enabled());
  off.put("k", "v");
  EXPECT_FALSE(off.get("k"));
}

TEST(Cache, CheckCountsWholeDamagedAndStrayFilesAndRepairs) {
  auto dir = test::temp_dir("cache-check");
  Cache cache(dir);
  cache.put("a", "alpha");
  cache.put("b", "beta");
  cache.put("c", "gamma");
  std::vector<std::filesystem::path> entries;
  for (const auto& e : std::filesystem::directory_iterator(dir)) entries.push_back(e.path());
  ASSERT_EQ(entries.size(), 3u);
  // Truncate one entry, and leave the temporary of a writer that is not running (no process
  // has a pid above the kernel's pid_max of 2^22).
  std::filesystem::resize_file(entries[0], std::filesystem::file_size(entries[0]) - 2);
  std::ofstream(dir / (entries[1].filename().string() + ".tmp.2147483646.0")) << "half";
  // A renamed entry is well framed but not where its key says: get() would never find it.
  std::filesystem::copy_file(entries[2], dir / "0000000000000000.entry");

  CacheReport r = cache.check();
  EXPECT_EQ(r.entries, 2u);
  EXPECT_EQ(r.damaged, 2u);
  EXPECT_EQ(r.temporaries, 1u);
  EXPECT_GT(r.bytes, 0u);

  r = cache.check(/*repair=*/true);
  EXPECT_EQ(r.damaged, 2u);
  r = cache.check();
  EXPECT_EQ(r.entries, 2u);
  EXPECT_EQ(r.damaged + r.temporaries, 0u);

  EXPECT_EQ(cache.clear(), 2u);
  EXPECT_EQ(cache.check().entries, 0u);
}
