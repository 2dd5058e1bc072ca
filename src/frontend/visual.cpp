#include "frontend/visual.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <random>

#include <omp.h>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/progress.hpp"
#include "core/frame_rate.hpp"

namespace talkhead {

void PrototypeOptions::validate() const {
  if (per_phone < 1) throw InputError("options", "prototype frames per phone must be >= 1");
  if (silence < 0) throw InputError("options", "prototype frames of silence must be >= 0");
  if (unlabelled < 3) throw InputError("options", "unlabelled prototype frames must be >= 3");
}

std::vector<FrameRef> select_prototypes(const std::vector<SentenceData>& sentences, const PrototypeOptions& options) {
  options.validate();
  std::map<std::string, std::vector<FrameRef>> by_phone;
  std::vector<FrameRef> all;
  for (std::size_t s = 0; s < sentences.size(); ++s)
    for (std::size_t f = 0; f < sentences[s].frames; ++f) {
      all.push_back({s, f});
      if (f < sentences[s].labels.size()) by_phone[sentences[s].labels[f].phone].push_back({s, f});
    }
  // std::mt19937_64 with std::shuffle's implementation-defined use is avoided: draw indices
  // with a fixed-width generator and partial Fisher-Yates, identical on every platform.
  std::mt19937_64 rng(options.seed);
  auto draw = [&](std::vector<FrameRef> pool, int n, std::vector<FrameRef>& out) {
    for (int i = 0; i < n && i < static_cast<int>(pool.size()); ++i) {
      std::size_t j = i + rng() % (pool.size() - i);
      std::swap(pool[i], pool[j]);
      out.push_back(pool[i]);
    }
  };
  std::vector<FrameRef> out;
  bool labelled = false;
  for (const auto& s : sentences) labelled |= !s.labels.empty();
  if (!labelled) {
    draw(all, options.unlabelled, out);
    return out;
  }
  for (const auto& [phone, frames] : by_phone) draw(frames, phone == "SIL" ? options.silence : options.per_phone, out);
  return out;
}

AppearanceModel build_appearance_model(const std::vector<std::filesystem::path>& media,
                                       const std::vector<FrameRef>& prototypes, const AamOptions& options,
                                       AamBuildReport* report) {
  std::map<std::size_t, std::vector<std::size_t>> wanted;  // sentence -> prototype indices
  for (std::size_t p = 0; p < prototypes.size(); ++p) wanted[prototypes[p].sentence].push_back(p);
  std::vector<std::pair<std::size_t, std::vector<std::size_t>>> jobs(wanted.begin(), wanted.end());
  std::vector<std::optional<std::pair<RgbImage, Shape>>> found(prototypes.size());
  std::exception_ptr error;
  Progress progress("AAM prototypes", jobs.size());
  SerialBlas serial;
#pragma omp parallel
  {
    std::unique_ptr<LandmarkDetector> detector;  // made in the loop, where its errors are caught
#pragma omp for schedule(dynamic)
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      try {
        if (!detector) detector = std::make_unique<LandmarkDetector>();
        // The video is read a frame at a time, up to its last prototype: a long take's frames
        // are never all in memory.
        const auto& wanted_here = jobs[j].second;
        std::size_t last = 0;
        for (std::size_t p : wanted_here) last = std::max(last, prototypes[p].frame);
        for_each_video_frame(media.at(jobs[j].first), [&](std::size_t k, VideoFrame& f) {
          for (std::size_t p : wanted_here)
            if (prototypes[p].frame == k)
              if (auto shape = detector->detect(f.image)) found[p] = std::make_pair(f.image, *shape);
          return k < last;
        });
      } catch (...) {
        auto e = std::make_exception_ptr(item_error(media.at(jobs[j].first).string(), "marking up its prototype frames"));
#pragma omp critical
        if (!error) error = e;
      }
      progress.tick();
    }
  }
  if (error) std::rethrow_exception(error);
  std::vector<RgbImage> images;
  std::vector<Shape> shapes;
  for (auto& f : found)
    if (f) {
      images.push_back(std::move(f->first));
      shapes.push_back(std::move(f->second));
    }
  if (report) {
    report->prototypes = images.size();
    report->no_face = prototypes.size() - images.size();
  }
  return AppearanceModel::build(images, shapes, options);
}

void trim_to_frames(SentenceFit& fit, std::size_t frames, const std::string& origin) {
  const auto rows = static_cast<std::size_t>(fit.params.rows());
  if (rows < frames)
    throw InputError(origin, "video has " + std::to_string(rows) + " frames but its features have " + std::to_string(frames));
  if (rows == frames) return;
  fit.params.conservativeResize(static_cast<Eigen::Index>(frames), Eigen::NoChange);
  fit.poses.resize(std::min(fit.poses.size(), frames));
  fit.landmarks68.resize(std::min(fit.landmarks68.size(), frames));
  fit.detected68.resize(std::min(fit.detected68.size(), frames));
  fit.failed.resize(std::min(fit.failed.size(), frames));
}

SentenceFit fit_sentence(const AppearanceModel& aam, const std::filesystem::path& media, LandmarkDetector& detector) {
  FrameFitter fitter(aam, detector, media.string());
  for_each_video_frame(media, [&](std::size_t, VideoFrame& f) {
    fitter.add(f.image);
    return true;
  });
  return fitter.finish();
}

namespace {

// Decoded frames a block-parallel fit holds at most: a batch is this many bytes of blocks.
constexpr std::size_t kBlockBatchBytes = std::size_t{1} << 30;

// Fits a batch of consecutive blocks (block b on thread b) and appends them to `whole` in
// order; a block whose first detection found no face is fitted again from the track before
// it, as one fitter going through every frame would have been.
void fit_block_batch(const AppearanceModel& aam, const std::vector<std::vector<RgbImage>>& batch,
                     std::vector<std::unique_ptr<LandmarkDetector>>& detectors, FrameFitter& whole,
                     const std::string& origin) {
  const int n = static_cast<int>(batch.size());
  for (int t = 0; t < n; ++t)  // made here, outside the parallel loop
    if (!detectors[static_cast<std::size_t>(t)]) detectors[static_cast<std::size_t>(t)] = std::make_unique<LandmarkDetector>();
  std::vector<std::unique_ptr<FrameFitter>> blocks(batch.size());
  std::vector<std::exception_ptr> errors(batch.size());
#pragma omp parallel for num_threads(n) schedule(static, 1)
  for (int b = 0; b < n; ++b) {
    try {  // a thread keeps to its own detector
      blocks[b] = std::make_unique<FrameFitter>(aam, *detectors[static_cast<std::size_t>(omp_get_thread_num())], origin);
      for (const auto& frame : batch[b]) blocks[b]->add(frame);
    } catch (...) {  // nothing may leave the parallel region
      errors[b] = std::current_exception();
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  for (std::size_t b = 0; b < batch.size(); ++b) {
    if (blocks[b]->first_detection_failed() && whole.track()) {
      blocks[b] = std::make_unique<FrameFitter>(aam, *detectors[0], origin, whole.track());
      for (const auto& frame : batch[b]) blocks[b]->add(frame);
    }
    std::move(*blocks[b]).append_to(whole);
  }
}

}  // namespace

SentenceFit fit_sentence_in_blocks(const AppearanceModel& aam, const std::filesystem::path& media, int threads) {
  if (threads <= 0) threads = omp_get_max_threads();
  if (threads <= 1) {
    LandmarkDetector detector;
    return fit_sentence(aam, media, detector);
  }
  std::vector<std::unique_ptr<LandmarkDetector>> detectors(static_cast<std::size_t>(threads));
  detectors[0] = std::make_unique<LandmarkDetector>();
  SerialBlas serial;  // as in fit_sentences: the threads own the cores
  FrameFitter whole(aam, *detectors[0], media.string());
  std::size_t per_batch = 0;  // blocks fitted at once, set at the first frame by its size
  std::vector<std::vector<RgbImage>> batch;
  for_each_video_frame(media, [&](std::size_t, VideoFrame& f) {
    if (per_batch == 0)
      per_batch = std::clamp<std::size_t>(kBlockBatchBytes / (kRedetectFrames * std::max<std::size_t>(f.image.data.size(), 1)),
                                          1, static_cast<std::size_t>(threads));
    if (per_batch == 1) {  // frames too large to hold a block per core: as fit_sentence
      whole.add(f.image);
      return true;
    }
    if (batch.empty() || batch.back().size() == kRedetectFrames) {
      if (batch.size() == per_batch) {
        fit_block_batch(aam, batch, detectors, whole, media.string());
        batch.clear();
      }
      batch.emplace_back();
    }
    batch.back().push_back(std::move(f.image));
    return true;
  });
  if (!batch.empty()) fit_block_batch(aam, batch, detectors, whole, media.string());
  return whole.finish();
}

SentenceFit fit_frames(const AppearanceModel& aam, const std::vector<RgbImage>& frames, LandmarkDetector& detector,
                       const std::string& origin) {
  FrameFitter fitter(aam, detector, origin);
  for (const auto& frame : frames) fitter.add(frame);
  return fitter.finish();
}

namespace {

bool track_lost(double texture_rms, double previous_texture_rms) {
  return texture_rms > kLostTrackCeiling ||
         texture_rms > std::max(kLostTrackFloor, kLostTrackRatio * previous_texture_rms);
}

}  // namespace

FrameFitter::FrameFitter(const AppearanceModel& aam, LandmarkDetector& detector, std::string origin,
                         std::optional<FaceTrack> track)
    : aam_(aam), detector_(detector), origin_(std::move(origin)), previous_(std::move(track)) {}

void FrameFitter::add(const RgbImage& frame) {
  // The per-frame products are small, and a threaded BLAS sums them in another order: serial
  // BLAS keeps a fit identical whether it runs alone or inside fit_sentences' parallel loop.
  SerialBlas serial;
  const std::size_t k = params_.size();
  params_.push_back(Eigen::VectorXd::Zero(aam_.params()));
  out_.poses.emplace_back();
  out_.landmarks68.emplace_back();
  out_.detected68.emplace_back();
  out_.failed.push_back(true);
  std::optional<Shape> marks;
  bool fresh = false;         // marks from a fresh detection, not the track
  bool detector_ran = false;  // on this frame
  if (!previous_ || k % kRedetectFrames == 0) {
    marks = detector_.detect(frame);
    ++out_.detections;
    detector_ran = true;
    fresh = marks.has_value();
    if (k == 0 && !fresh) first_detection_failed_ = true;
    if (!marks && previous_) marks = detector_.track(frame, previous_->points);
  } else {
    marks = detector_.track(frame, previous_->points);
  }
  if (!marks) return;
  AamFit fit = aam_.search(frame, aam_.project(frame, aam_.points().select(*marks)));
  // A tracked box can slide off the face: an error far above the last frame's, or above any
  // good fit's, means it has. Detect afresh (unless that has just failed on this frame); without
  // a face the track ends, and the next frame detects again.
  if (previous_ && !fresh && track_lost(fit.texture_rms, previous_->texture_rms)) {
    marks.reset();
    if (!detector_ran) {
      ++out_.detections;
      marks = detector_.detect(frame);
    }
    if (!marks) {
      previous_.reset();
      return;
    }
    fit = aam_.search(frame, aam_.project(frame, aam_.points().select(*marks)));
  }
  const Shape detected = aam_.points().select(*marks);
  rmse_.push_back(std::sqrt((fit.shape - detected).rowwise().squaredNorm().mean()));
  psnr_.push_back(aam_.psnr(frame, fit));
  params_[k] = fit.c;
  out_.poses[k] = fit.pose;
  const auto& set = aam_.points().indices;
  Shape full = *marks;
  for (std::size_t i = 0; i < set.size(); ++i) full.row(set[i]) = fit.shape.row(i);
  out_.landmarks68[k] = full;
  out_.detected68[k] = *marks;
  out_.failed[k] = false;
  previous_ = FaceTrack{*marks, fit.texture_rms};
}

void FrameFitter::append_to(FrameFitter& whole) && {
  auto move_all = [](auto& from, auto& to) { to.insert(to.end(), std::make_move_iterator(from.begin()), std::make_move_iterator(from.end())); };
  move_all(params_, whole.params_);
  move_all(out_.poses, whole.out_.poses);
  move_all(out_.landmarks68, whole.out_.landmarks68);
  move_all(out_.detected68, whole.out_.detected68);
  whole.out_.failed.insert(whole.out_.failed.end(), out_.failed.begin(), out_.failed.end());
  whole.rmse_.insert(whole.rmse_.end(), rmse_.begin(), rmse_.end());
  whole.psnr_.insert(whole.psnr_.end(), psnr_.begin(), psnr_.end());
  whole.out_.detections += out_.detections;
  whole.previous_ = std::move(previous_);
}

SentenceFit FrameFitter::finish() {
  const std::size_t n = params_.size();
  if (n == 0) throw InputError(origin_, "no video frames");
  if (rmse_.empty()) throw NoFaceFound(origin_);
  double rmse_sum = 0, psnr_sum = 0;
  for (double v : rmse_) rmse_sum += v;
  for (double v : psnr_) psnr_sum += v;
  SentenceFit out = std::move(out_);
  out.params.resize(static_cast<Eigen::Index>(n), aam_.params());
  for (std::size_t k = 0; k < n; ++k) out.params.row(static_cast<Eigen::Index>(k)) = params_[k].transpose();
  params_.clear();
  // Fill faceless frames from the nearest fitted frame (earlier one on ties).
  for (std::size_t k = 0; k < n; ++k) {
    if (!out.failed[k]) continue;
    for (std::size_t d = 1; d < n; ++d) {
      std::size_t src = n;
      if (k >= d && !out.failed[k - d]) src = k - d;
      else if (k + d < n && !out.failed[k + d]) src = k + d;
      if (src == n) continue;
      out.params.row(k) = out.params.row(src);
      out.poses[k] = out.poses[src];
      out.landmarks68[k] = out.landmarks68[src];
      out.detected68[k] = out.detected68[src];
      break;
    }
  }
  out.landmark_rmse = rmse_sum / static_cast<double>(rmse_.size());
  out.psnr_db = psnr_sum / static_cast<double>(psnr_.size());
  return out;
}

Eigen::RowVectorXd normalise_pose(Eigen::MatrixXd& params) {
  Eigen::RowVectorXd mean = params.colwise().mean();
  params.rowwise() -= mean;
  return mean;
}

}  // namespace talkhead
