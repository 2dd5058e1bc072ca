// Crafted model files: a real small model (TALKHEAD_FUZZ_MODEL, trained by scripts/run-fuzzers)
// whose content is edited and whose checksums are then recomputed, so the edits reach the
// loader's checks instead of stopping at a checksum. Each edited model that loads is asked to
// animate a short input by both methods and every baseline, and to render a frame: the result
// must be a clean InputError or finite output, never a crash or a sanitizer report.
//
// Input: a list of edits, each 1 byte target (0: the model record's payload; n > 0: the payload
// of record n-1 after it — the AAM inside it, and every SGPDM after it), 4 bytes offset (modulo that payload's size),
// 1 byte length (1..8), then that many bytes written at the offset.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/binary.hpp"
#include "core/text.hpp"
#include "fuzz_common.hpp"
#include "model/talking_head.hpp"
#include "render/render.hpp"

using namespace talkhead;

namespace {

constexpr std::size_t kHeader = 20;  // magic 8, version 4, payload size 8; checksum 8 after

struct Seed {
  std::string bytes;
  std::vector<std::size_t> records;  // offsets of the outer record (0) and every nested one
  FeatureMatrix audio;
  std::vector<FrameLabel> labels;
};

Seed& seed() {
  static Seed s;
  return s;
}

std::uint64_t payload_size(const std::string& b, std::size_t record) {
  std::uint64_t n = 0;
  std::memcpy(&n, b.data() + record + 12, sizeof n);
  return n;
}

// Recomputes the checksum of every record whose size field still frames it, last first (the
// AAM lies inside the model record's payload; the state models follow it, each on its own).
void fix_checksums(std::string& b, const std::vector<std::size_t>& records) {
  for (auto it = records.rbegin(); it != records.rend(); ++it) {
    const std::size_t r = *it;
    const std::uint64_t n = payload_size(b, r);
    if (n > b.size() || r + kHeader + n + 8 > b.size()) continue;
    const std::uint64_t sum = record_checksum(std::string_view(b.data() + r + kHeader, n));
    std::memcpy(b.data() + r + kHeader + n, &sum, sizeof sum);
  }
}

void animate(const TalkingHeadModel& m) {
  const auto& s = seed();
  SynthesisOptions o;
  o.iterations = 3;
  for (const std::string method : {"optimise", "predict"}) {
    SynthesisResult r = m.animate(method, s.audio, s.labels, o);
    if (!r.features.allFinite() || !r.params.allFinite()) abort();  // animate() promised
    if (method == "optimise") {
      Eigen::MatrixXd first = (r.params.topRows(1).rowwise() + m.mean_offset());
      render_faces(m.aam(), first, {m.background_pose()}, m.background());
    }
  }
  for (const auto& b : m.trained_methods())
    if (!m.animate(b->name(), s.audio, s.labels, o).params.allFinite()) abort();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* path = std::getenv("TALKHEAD_FUZZ_MODEL");
  if (!path || !*path) {
    std::fprintf(stderr, "fuzz_model_content: set TALKHEAD_FUZZ_MODEL to a small trained model file\n");
    std::exit(1);
  }
  auto& s = seed();
  s.bytes = read_file(path);
  const TalkingHeadModel m = TalkingHeadModel::read(s.bytes, path);  // the seed itself must load
  s.records.push_back(0);
  for (const char* magic : {"THAAM\0\0\0", "THSGPDM"}) {
    for (std::size_t p = s.bytes.find(std::string_view(magic, 8), kHeader); p != std::string::npos;
         p = s.bytes.find(std::string_view(magic, 8), p + 8))
      s.records.push_back(p);
  }
  std::sort(s.records.begin(), s.records.end());
  // 32 frames of a GRID-like phrase; audio in the model's width, smooth and of unit scale.
  const char* phones[] = {"SIL", "B", "IH", "N", "B", "L", "UW", "AE", "T", "EH", "F", "T", "UW", "N", "AW", "SIL"};
  const Eigen::Index dims = m.sgpdm(0).audio_params().log_w.size();
  s.audio.resize(32, dims);
  for (Eigen::Index t = 0; t < 32; ++t) {
    s.labels.push_back({phones[t / 2], "w"});
    for (Eigen::Index c = 0; c < dims; ++c) s.audio(t, c) = 5.0 * std::sin(0.3 * t + c);
  }
  animate(m);
  std::fprintf(stderr, "fuzz_model_content: seed model %s, %zu bytes, %zu records\n", path, s.bytes.size(),
               s.records.size());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto& s = seed();
  std::string b = s.bytes;
  std::size_t i = 0;
  while (i + 6 <= size) {
    const std::size_t record = s.records[data[i] % s.records.size()];
    std::uint32_t offset = 0;
    std::memcpy(&offset, data + i + 1, 4);
    const std::size_t len = 1 + data[i + 5] % 8;
    i += 6;
    const std::uint64_t n = payload_size(s.bytes, record);
    for (std::size_t j = 0; j < len && i < size; ++j, ++i) b[record + kHeader + (offset + j) % n] = static_cast<char>(data[i]);
  }
  fix_checksums(b, s.records);
  fuzz::expect_clean([&] { animate(TalkingHeadModel::read(b, "fuzz.thm")); });
  return 0;
}
