#include "frontend/prototypes.hpp"

#include <algorithm>
#include <map>
#include <random>

#include "core/error.hpp"
#include "face/procrustes.hpp"

namespace talkhead {

void PrototypeOptions::validate() const {
  if (per_phone < 1) throw InputError("options", "prototype frames per phone must be >= 1");
  if (silence < 0) throw InputError("options", "prototype frames of silence must be >= 0");
  if (unlabelled < 3) throw InputError("options", "unlabelled prototype frames must be >= 3");
  if (candidates < 1 || candidates > 20)
    throw InputError("options", "prototype candidates per prototype must be 1-20, got " + std::to_string(candidates));
}

std::vector<PrototypeGroup> draw_prototype_candidates(const std::vector<SentenceData>& sentences,
                                                      const PrototypeOptions& options) {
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
  auto group = [&](std::string phone, std::vector<FrameRef> pool, int keep) {
    PrototypeGroup g{std::move(phone), {}, 0};
    const std::size_t n = std::min(pool.size(), static_cast<std::size_t>(keep) * options.candidates);
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t j = i + rng() % (pool.size() - i);
      std::swap(pool[i], pool[j]);
      g.candidates.push_back(pool[i]);
    }
    g.keep = std::min(n, static_cast<std::size_t>(keep));
    return g;
  };
  std::vector<PrototypeGroup> out;
  bool labelled = false;
  for (const auto& s : sentences) labelled |= !s.labels.empty();
  if (!labelled) {
    out.push_back(group("", all, options.unlabelled));
    return out;
  }
  for (const auto& [phone, frames] : by_phone) {
    auto g = group(phone, frames, phone == "SIL" ? options.silence : options.per_phone);
    if (!g.candidates.empty()) out.push_back(std::move(g));
  }
  return out;
}

namespace {

// The moving part of the face in speech: dlib's mouth (48-67) and the jaw below the ears.
constexpr int kJawFirst = 4, kJawLast = 12, kMouthFirst = 48, kMouthLast = 67;

// Each shape's mouth and jaw as a row, in the frame of the shapes' Procrustes mean.
Eigen::MatrixXd mouth_features(const std::vector<Shape>& shapes) {
  const ProcrustesResult p = generalized_procrustes(shapes);
  const int points = (kJawLast - kJawFirst + 1) + (kMouthLast - kMouthFirst + 1);
  Eigen::MatrixXd f(static_cast<Eigen::Index>(shapes.size()), 2 * points);
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    const Shape s = p.to_mean[i].apply(shapes[i]);
    int c = 0;
    for (int k = 0; k < 68; ++k)
      if ((k >= kJawFirst && k <= kJawLast) || k >= kMouthFirst) {
        f(static_cast<Eigen::Index>(i), c++) = s(k, 0);
        f(static_cast<Eigen::Index>(i), c++) = s(k, 1);
      }
  }
  return f;
}

}  // namespace

std::vector<std::size_t> cover_mouth_shapes(const std::vector<std::optional<Shape>>& shapes,
                                            const std::vector<std::size_t>& group,
                                            const std::vector<std::size_t>& keep) {
  std::vector<std::size_t> usable;  // candidates with a 68-point shape
  std::vector<Shape> found;
  for (std::size_t i = 0; i < shapes.size(); ++i)
    if (shapes[i] && shapes[i]->rows() == 68) {
      usable.push_back(i);
      found.push_back(*shapes[i]);
    }
  std::vector<std::size_t> room = keep;
  std::vector<std::size_t> kept;
  if (found.size() < 2) {  // nothing to compare: keep what there is
    for (std::size_t i : usable)
      if (room.at(group.at(i)) > 0) --room[group[i]], kept.push_back(i);
    return kept;
  }
  const Eigen::MatrixXd f = mouth_features(found);
  const Eigen::Index n = f.rows();
  Eigen::MatrixXd dist(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) dist(i, j) = (f.row(i) - f.row(j)).norm();
  // Distances are capped at the median distance to the mean mouth: a candidate counts as
  // covered as far as a kept one is nearer than that, so a cluster of like frames outweighs a
  // lone odd one (a failed markup), which is kept only when its group has nothing better.
  const Eigen::RowVectorXd mean = f.colwise().mean();
  std::vector<double> to_mean(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) to_mean[i] = (f.row(i) - mean).norm();
  std::nth_element(to_mean.begin(), to_mean.begin() + n / 2, to_mean.end());
  const double cap = std::max(to_mean[n / 2], 1e-12);
  dist = dist.cwiseMin(cap);
  Eigen::VectorXd nearest = Eigen::VectorXd::Constant(n, cap);  // to the nearest kept candidate
  std::vector<bool> taken(static_cast<std::size_t>(n), false);
  for (;;) {
    Eigen::Index best = -1;
    double best_gain = -1;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (taken[j] || room.at(group.at(usable[j])) == 0) continue;
      const double gain = (nearest - dist.col(j)).cwiseMax(0.0).sum();
      if (gain > best_gain) best = j, best_gain = gain;
    }
    if (best < 0) break;
    taken[best] = true;
    --room[group[usable[best]]];
    nearest = nearest.cwiseMin(dist.col(best));
  }
  for (Eigen::Index j = 0; j < n; ++j)
    if (taken[j]) kept.push_back(usable[j]);
  return kept;
}

}  // namespace talkhead
