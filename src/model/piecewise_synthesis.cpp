#include "model/piecewise_synthesis.hpp"

#include <algorithm>
#include <stdexcept>

#include "core/error.hpp"
#include "core/frame_rate.hpp"
#include "model/filter.hpp"

namespace talkhead {

PiecewiseSynthesis::PiecewiseSynthesis(const TalkingHeadModel& model, std::string method, SynthesisOptions options,
                                       const std::vector<FrameLabel>& line, LineInputSource inputs)
    : model_(model), method_(std::move(method)), options_(options), inputs_(std::move(inputs)) {
  const Method& m = model_.method(method_);  // InputError("method", ...) for a name it does not hold
  method_ = m.name();
  context_ = m.context_frames();
  if ((ssgpdm_ = dynamic_cast<const SsgpdmMethod*>(&m))) {
    kind_ = Kind::ssgpdm;
    options_.validate();
    if (std::none_of(line.begin(), line.end(), [](const FrameLabel& l) { return l.phone != "SIL"; }))
      throw InputError("synthesis input", "no speech: every frame is silence");
  } else {
    kind_ = context_ >= 0 ? Kind::window : Kind::whole;
  }
  if (line.empty()) throw InputError("synthesis input", "no frames");
  states_ = model_.frame_states(line, &unseen_);
}

Eigen::MatrixXd PiecewiseSynthesis::params(std::size_t first, std::size_t last) {
  if (first != next_ || last <= first || last > frames())
    throw std::logic_error("PiecewiseSynthesis::params: pieces must follow each other");
  next_ = last;
  const auto n = static_cast<Eigen::Index>(last - first);
  switch (kind_) {
    case Kind::window: return windowed(first, last);
    case Kind::ssgpdm: return ssgpdm(first, last);
    case Kind::whole:
      if (whole_.size() == 0) {
        const LineInputs in = inputs_(0, frames());
        whole_ = model_.animate(method_, in.audio, in.labels, options_).params;
      }
      return whole_.middleRows(static_cast<Eigen::Index>(first), n);
  }
  throw std::logic_error("PiecewiseSynthesis: unknown kind");
}

Eigen::MatrixXd PiecewiseSynthesis::windowed(std::size_t first, std::size_t last) {
  const auto c = static_cast<std::size_t>(context_);
  const std::size_t a = first - std::min(first, c), b = std::min(frames(), last + c);
  const LineInputs in = inputs_(a, b);
  return model_.animate(method_, in.audio, in.labels, options_)
      .params.middleRows(static_cast<Eigen::Index>(first - a), static_cast<Eigen::Index>(last - first));
}

Eigen::MatrixXd PiecewiseSynthesis::ssgpdm(std::size_t first, std::size_t last) {
  const std::size_t margin = options_.lowpass_hz > 0 ? kFilterMargin : 0;
  const std::size_t from = first - std::min(first, margin), to = std::min(frames(), last + margin);
  // Raw frames before `from` are needed no more (pieces only move on), except the last one a
  // run to come is held to, which raw_until() keeps.
  if (raw_.rows() > 0) {
    const std::size_t keep_from = std::min(from, raw_first_ + static_cast<std::size_t>(raw_.rows()) - 1);
    if (keep_from > raw_first_) {
      raw_ = Eigen::MatrixXd(raw_.bottomRows(raw_.rows() - static_cast<Eigen::Index>(keep_from - raw_first_)));
      raw_first_ = keep_from;
    }
  }
  raw_until(to);
  const Eigen::MatrixXd filtered = zero_phase_lowpass(
      raw_.middleRows(static_cast<Eigen::Index>(from - raw_first_), static_cast<Eigen::Index>(to - from)), options_.lowpass_hz,
      kFrameRate);
  return model_.to_params(filtered.middleRows(static_cast<Eigen::Index>(first - from), static_cast<Eigen::Index>(last - first)));
}

void PiecewiseSynthesis::raw_until(std::size_t end) {
  const std::size_t have = raw_first_ + static_cast<std::size_t>(raw_.rows());
  if (have >= end) return;
  std::size_t stop = end;  // a run is one problem: it is never cut
  while (stop < frames() && states_[stop] == states_[stop - 1]) ++stop;
  const auto c = static_cast<std::size_t>(ssgpdm_->model().input_context());
  const std::size_t a = have - std::min(have, c), b = std::min(frames(), stop + c);
  const LineInputs in = inputs_(a, b);
  const Eigen::MatrixXd Y = model_.state_audio(in.audio, in.labels)
                                .middleRows(static_cast<Eigen::Index>(have - a), static_cast<Eigen::Index>(stop - have));
  const std::vector<int> states(states_.begin() + static_cast<std::ptrdiff_t>(have),
                                states_.begin() + static_cast<std::ptrdiff_t>(stop));
  const Eigen::RowVectorXd previous = raw_.rows() ? Eigen::RowVectorXd(raw_.row(raw_.rows() - 1)) : Eigen::RowVectorXd();
  const Eigen::MatrixXd Z =
      ssgpdm_->model().synthesise_runs(Y, states, raw_.rows() ? &previous : nullptr, ssgpdm_->algorithm(), options_);
  if (raw_.rows() == 0) {
    raw_ = Z;
    raw_first_ = have;
    return;
  }
  Eigen::MatrixXd joined(raw_.rows() + Z.rows(), Z.cols());
  joined << raw_, Z;
  raw_ = std::move(joined);
}

}  // namespace talkhead
