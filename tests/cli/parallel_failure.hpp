// Failures injected inside parallel work (core/failpoint.hpp): a library's exception or running
// out of memory in a parallel stage of training must be one error line naming what failed,
// exit 1, and no model file or temporary left.
#pragma once
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "test_paths.hpp"

namespace talkhead::test {

struct Injected {
  std::string point, message;  // TALKHEAD_FAILPOINT's value, what the error line must say
};

// `talkhead train` on two embedded sentences, once per injection.
inline void expect_clean_failures(const std::string& tag, const std::vector<Injected>& cases) {
  const auto dir = temp_dir(tag);
  std::ifstream names(mini_corpus() / "splits/train.txt");
  std::string a, b;
  names >> a >> b;
  put(dir / "train.txt", a + "\n" + b + "\n");
  const std::string train = "-q train " + quote(mini_corpus().string()) + " --split " +
                            quote((dir / "train.txt").string()) + " --cache " + quote((dir / "cache").string()) +
                            " --max-frames 20 --texture-scale 0.25 --train-iterations 5 --no-networks -o ";
  for (const Injected& c : cases) {
    SCOPED_TRACE(c.point);
    const auto out = dir / (c.point + ".thm");
    ASSERT_EQ(setenv("TALKHEAD_FAILPOINT", c.point.c_str(), 1), 0);
    const auto r = run_talkhead(train + quote(out.string()));
    unsetenv("TALKHEAD_FAILPOINT");
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("talkhead: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
  // Nothing but the split file and the cache is left in the directory: no model, no temporary.
  std::size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    entries += e.path().filename() != "train.txt" && e.path().filename() != "cache";
  EXPECT_EQ(entries, 0u);
  if (std::filesystem::exists(dir / "cache"))  // no torn entry
    EXPECT_EQ(run_talkhead("cache check --cache " + quote((dir / "cache").string())).exit_code, 0);
}

}  // namespace talkhead::test
