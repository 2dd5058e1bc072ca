#include <gtest/gtest.h>

#include <fstream>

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
