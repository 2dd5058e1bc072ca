// Binary model files: SGPDM and AAM records, the talking-head model file, cached sentences.
#include "fuzz_common.hpp"
#include "gp/sgpdm.hpp"
#include "frontend/frontend.hpp"
#include "model/talking_head.hpp"

using namespace talkhead;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  fuzz::expect_clean([&] {
    std::size_t pos = 0;
    gp::Sgpdm::read(bytes, pos, "fuzz");
  });
  fuzz::expect_clean([&] {
    std::size_t pos = 0;
    AppearanceModel::read(bytes, pos, "fuzz");
  });
  fuzz::expect_clean([&] { TalkingHeadModel::load(fuzz::scratch(data, size, ".thm")); });
  fuzz::expect_clean([&] { deserialise(bytes, "fuzz"); });
  return 0;
}
