// The pipeline.small_model fixture: trains the pipeline tests' small model once per CTest run
// and saves it where their processes load it.
// Usage: write_small_model OUT.thm
#include <cstdio>
#include <exception>

#include "pipeline/small_model.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_small_model OUT.thm\n");
    return 2;
  }
  try {
    talkhead::test::train_small_model().save(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "write_small_model: %s\n", e.what());
    return 1;
  }
  return 0;
}
