// AAM fits of whole sentences, cached by media and model content.
#include "core/binary.hpp"
#include "core/error.hpp"
#include "core/failpoint.hpp"
#include "core/parallel.hpp"
#include "core/progress.hpp"
#include "core/text.hpp"
#include "frontend/visual.hpp"

namespace talkhead {
namespace {

constexpr char kMagic[8] = {'T', 'H', 'F', 'I', 'T', '\0', '\0', '\0'};
constexpr std::uint32_t kFitVersion = 3;  // 2: XXH3 checksum; 3: dlib's own points

}  // namespace

std::string serialise_fit(const SentenceFit& f) {
  BinaryWriter w;
  w.put_matrix(f.params);
  w.put<std::uint64_t>(f.poses.size());
  for (std::size_t k = 0; k < f.poses.size(); ++k) {
    for (double v : {f.poses[k].a, f.poses[k].b, f.poses[k].tx, f.poses[k].ty}) w.put<double>(v);
    w.put<std::uint8_t>(f.failed[k]);
    w.put_matrix(f.landmarks68[k]);
    w.put_matrix(f.detected68[k]);
  }
  w.put<double>(f.landmark_rmse);
  w.put<double>(f.psnr_db);
  w.put<std::uint64_t>(f.detections);
  std::string out;
  write_record(out, kMagic, kFitVersion, w.bytes());
  return out;
}

SentenceFit deserialise_fit(const std::string& bytes, const std::string& origin) {
  std::size_t pos = 0;
  BinaryReader r = read_record(bytes, pos, kMagic, kFitVersion, origin, "cached fit");
  SentenceFit f;
  r.matrix_into(f.params);
  auto n = r.count(1u << 24);
  if (n != static_cast<std::uint64_t>(f.params.rows())) r.fail("is inconsistent");
  for (std::uint64_t k = 0; k < n; ++k) {
    f.poses.push_back({r.real(), r.real(), r.real(), r.real()});
    f.failed.push_back(r.get<std::uint8_t>() != 0);
    r.matrix_into(f.landmarks68.emplace_back());
    r.matrix_into(f.detected68.emplace_back());
    if (f.landmarks68.back().rows() != 68 || f.detected68.back().rows() != 68)
      r.fail("has a landmark set that is not 68 points");
  }
  f.landmark_rmse = r.real();
  f.psnr_db = r.real();
  f.detections = r.get<std::uint64_t>();
  return f;
}

std::vector<SentenceFit> fit_sentences(const AppearanceModel& aam, const std::vector<std::filesystem::path>& media,
                                       const Cache& cache, std::vector<std::string>* messages) {
  std::string model_bytes;
  aam.write(model_bytes);
  const std::string model_sum = hex64(fnv1a64(model_bytes));
  std::vector<SentenceFit> out(media.size());
  std::vector<std::exception_ptr> errors(media.size());
  Progress progress("AAM fit", media.size());
  SerialBlas serial;
  // One video (a take, or synth's input) has its blocks fitted on the cores instead.
  const bool one = media.size() == 1;
#pragma omp parallel if (!one)
  {
    std::unique_ptr<LandmarkDetector> detector;  // only when a fit is not cached
#pragma omp for schedule(dynamic)
    for (std::size_t i = 0; i < media.size(); ++i) {
      try {
        failpoint("fit");
        // 2: frames decoded under the media policy; 3: with dlib's own points; 4: the face
        // detected afresh every kRedetectFrames; 5: a lost track told by its error's rise.
        const std::string key = "fit5|" + file_checksum(media[i]) + "|" + model_sum;
        std::optional<SentenceFit> fit;
        if (auto bytes = cache.get(key)) {
          try {
            fit = deserialise_fit(*bytes, media[i].string());
          } catch (const InputError&) {
          }
        }
        if (!fit) {
          if (one) {
            fit = fit_sentence_in_blocks(aam, media[i], 0);
          } else {
            if (!detector) detector = std::make_unique<LandmarkDetector>();
            fit = fit_sentence(aam, media[i], *detector);
          }
          cache.put(key, serialise_fit(*fit));
        }
        out[i] = std::move(*fit);
      } catch (...) {  // nothing may leave the parallel region
        errors[i] = std::make_exception_ptr(item_error(media[i].string(), "fitting the AAM"));
      }
      progress.tick();
    }
  }
  if (messages) messages->assign(media.size(), "");
  for (std::size_t i = 0; i < errors.size(); ++i) {
    if (!errors[i]) continue;
    if (!messages) std::rethrow_exception(errors[i]);
    try {
      std::rethrow_exception(errors[i]);
    } catch (const InputError& e) {
      (*messages)[i] = e.what();
    }
  }
  return out;
}

}  // namespace talkhead
