// GRID .align, HTK .lab and TextGrid readers, and per-frame conversion of what they return.
#include "corpus/label_files.hpp"
#include "corpus/labels.hpp"
#include "fuzz_common.hpp"

using namespace talkhead;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  for (const char* ext : {".align", ".lab", ".TextGrid"}) {
    auto path = fuzz::scratch(data, size, ext);
    fuzz::expect_clean([&] {
      Segments s = read_label_file(path);
      if (!s.empty() && s.back().end < 1000) frame_tokens(s);
    });
  }
  return 0;
}
