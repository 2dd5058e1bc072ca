// The model of the slow CLI tests: 8 training and 3 validation sentences of the embedded corpus,
// small everything, every method (tests/support/train-test-model). Under CTest the
// trained_test_model fixture trains it once for the whole run (TALKHEAD_TRAINED_MODEL); each test
// process copies that folder into its own, so that what a test writes beside the model never
// meets another's. A test program run by hand trains it once per process.
#pragma once
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "cli_runner.hpp"
#include "test_paths.hpp"

namespace talkhead::test {

struct Trained {
  std::filesystem::path dir, model;
};

inline const Trained& trained() {
  static const Trained t = [] {
    Trained x;
    x.dir = temp_dir("cli-methods");
    x.model = x.dir / "m.thm";
    if (const char* fixture = std::getenv("TALKHEAD_TRAINED_MODEL")) {
      std::filesystem::copy(fixture, x.dir, std::filesystem::copy_options::recursive);
    } else {
      const std::string cmd = quote((source_dir() / "tests/support/train-test-model").string()) + " " +
                              quote(TALKHEAD_BIN) + " " + quote(mini_corpus().string()) + " " +
                              quote(x.dir.string());
      EXPECT_EQ(std::system(cmd.c_str()), 0);
    }
    EXPECT_NE(slurp(x.dir / "train.log").find("synth's default:"), std::string::npos) << slurp(x.dir / "train.log");
    return x;
  }();
  return t;
}

}  // namespace talkhead::test
