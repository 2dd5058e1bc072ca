// A small model trained through the binary (about a minute), once per test process, for the
// slow CLI tests: 8 training and 3 validation sentences of the embedded corpus, small
// everything, every method.
#pragma once
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cli_runner.hpp"
#include "test_paths.hpp"

namespace talkhead::test {

struct Trained {
  std::filesystem::path dir, model;
};

// 8 training and 3 validation sentences of the embedded corpus, small everything.
inline const Trained& trained() {
  static const Trained t = [] {
    Trained x;
    x.dir = temp_dir("cli-methods");
    x.model = x.dir / "m.thm";
    std::ifstream in(mini_corpus() / "splits/train.txt");
    std::string name, train, validation;
    for (int k = 0; k < 11 && in >> name; ++k) (k < 8 ? train : validation) += name + "\n";
    put(x.dir / "train.txt", train);
    put(x.dir / "validation.txt", validation);
    auto r = run_talkhead("-q train " + quote(mini_corpus().string()) + " --split " +
                          quote((x.dir / "train.txt").string()) + " --validation " +
                          quote((x.dir / "validation.txt").string()) + " -o " + quote(x.model.string()) +
                          " --cache " + quote((x.dir / "cache").string()) +
                          " --max-frames 20 --texture-scale 0.25 --train-iterations 10 --dnn-hidden 32"
                          " --dnn-depth 1 --dnn-epochs 3 --stream-hidden 32 --stream-depth 1"
                          " --sparse-sgpdm --sparse-inducing 100 --sparse-iterations 100");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("synth's default:"), std::string::npos) << r.err;
    return x;
  }();
  return t;
}

}  // namespace talkhead::test
