// .pts landmarks, feature CSV, CMUdict dictionaries, VLMM JSON.
#include "core/csv.hpp"
#include "face/landmarks.hpp"
#include "fuzz_common.hpp"
#include "phonetics/dictionary.hpp"
#include "vlmm/vlmm.hpp"

using namespace talkhead;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::expect_clean([&] { read_pts(fuzz::scratch(data, size, ".pts")); });
  fuzz::expect_clean([&] { read_csv(fuzz::scratch(data, size, ".csv")); });
  fuzz::expect_clean([&] { PronouncingDictionary::load(fuzz::scratch(data, size, ".dict")); });
  fuzz::expect_clean([&] {
    Vlmm v = Vlmm::from_json(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
    v.segment({"SIL", "B", "IH", "N", "SIL"});
  });
  return 0;
}
