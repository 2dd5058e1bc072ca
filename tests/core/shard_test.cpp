#include "core/shard.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "core/error.hpp"

namespace talkhead {
namespace {

TEST(Shard, ParsesIOverNAndRefusesEverythingElse) {
  const Shard s = Shard::parse("2/5");
  EXPECT_EQ(s.index, 2u);
  EXPECT_EQ(s.count, 5u);
  EXPECT_EQ(s.text(), "2/5");
  EXPECT_TRUE(Shard::parse("0/1").whole());
  for (const char* bad : {"", "3", "5/5", "-1/3", "1/0", "a/b", "1/3x", " 1/3", "1//3", "1/100001"})
    EXPECT_THROW(Shard::parse(bad), InputError) << bad;
}

TEST(Shard, EveryNameIsInExactlyOneShardWhateverTheOthers) {
  std::set<std::string> names;
  for (int i = 0; i < 500; ++i) names.insert("sentence" + std::to_string(i));
  for (std::size_t n : {1u, 2u, 3u, 7u}) {
    std::size_t total = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Shard s{i, n};
      std::size_t held = 0;
      for (const auto& name : names) held += s.holds(name);
      total += held;
      if (n > 1) EXPECT_GT(held, 500 / n / 2) << "shard " << i << "/" << n << " holds too few";
    }
    EXPECT_EQ(total, names.size()) << n;
  }
  // By name alone: the same name is in the same shard in any list.
  EXPECT_EQ(Shard({1, 3}).holds("bbaf3s"), Shard({1, 3}).holds(std::string("bbaf3s")));
  EXPECT_TRUE(Shard{}.holds("anything"));
}

}  // namespace
}  // namespace talkhead
