#include "methods/voice_puppetry.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "core/error.hpp"
#include "metrics/metrics.hpp"

namespace talkhead {
namespace {

constexpr double kVarFloor = 1e-4;

// [z, dz] with dz_0 = 0.
Eigen::MatrixXd with_velocity(const Eigen::MatrixXd& z) {
  Eigen::MatrixXd out(z.rows(), 2 * z.cols());
  out.leftCols(z.cols()) = z;
  out.rightCols(z.cols()).row(0).setZero();
  if (z.rows() > 1) out.rightCols(z.cols()).bottomRows(z.rows() - 1) = z.bottomRows(z.rows() - 1) - z.topRows(z.rows() - 1);
  return out;
}

Eigen::MatrixXd log_emission(const Eigen::MatrixXd& x, const Eigen::MatrixXd& mean, const Eigen::MatrixXd& var) {
  Eigen::MatrixXd out(x.rows(), mean.rows());
  for (Eigen::Index s = 0; s < mean.rows(); ++s) {
    const Eigen::RowVectorXd inv = var.row(s).cwiseInverse();
    const double norm = -0.5 * (var.row(s).array().log().sum() + x.cols() * std::log(2 * std::numbers::pi));
    out.col(s) = ((x.rowwise() - mean.row(s)).array().square().rowwise() * inv.array()).rowwise().sum() * -0.5 + norm;
  }
  return out;
}

class VoicePuppetry : public Method {
 public:
  VoicePuppetry(GaussianHmm hmm, Eigen::MatrixXd audio_mean, Eigen::MatrixXd audio_var)
      : hmm_(std::move(hmm)), audio_mean_(std::move(audio_mean)), audio_var_(std::move(audio_var)) {}
  std::string name() const override { return "voice-puppetry"; }
  std::string settings() const override { return "states=" + std::to_string(hmm_.mean.rows()); }
  bool fits(Eigen::Index audio_dims, Eigen::Index params) const override {
    return hmm_.mean.cols() == 2 * params && audio_mean_.cols() == audio_dims;
  }
  Eigen::MatrixXd predict(const Eigen::MatrixXd& audio, const std::vector<std::string>&,
                          const SynthesisOptions&) const override {
    if (audio.cols() != audio_mean_.cols()) throw InputError("voice-puppetry", "audio width does not match the model");
    std::vector<int> path = hmm_.viterbi(log_emission(audio, audio_mean_, audio_var_));
    const Eigen::Index T = audio.rows(), D = hmm_.mean.cols() / 2;
    Eigen::MatrixXd m(T, D), v(T, D), dm(T, D), dv(T, D);
    for (Eigen::Index t = 0; t < T; ++t) {
      m.row(t) = hmm_.mean.row(path[t]).head(D);
      v.row(t) = hmm_.var.row(path[t]).head(D);
      dm.row(t) = hmm_.mean.row(path[t]).tail(D);
      dv.row(t) = hmm_.var.row(path[t]).tail(D);
    }
    return most_likely_trajectory(m, v, dm, dv);
  }
  int context_frames() const override { return -1; }  // the whole line
  void write(BinaryWriter& w) const override {
    w.put_string(name());
    w.put_matrix(hmm_.initial);
    w.put_matrix(hmm_.transition);
    w.put_matrix(hmm_.mean);
    w.put_matrix(hmm_.var);
    w.put_matrix(audio_mean_);
    w.put_matrix(audio_var_);
  }

 private:
  GaussianHmm hmm_;
  Eigen::MatrixXd audio_mean_, audio_var_;
};

MethodPtr fit(const MethodTrainingData& d, int states, int iterations) {
  std::vector<Eigen::MatrixXd> seqs;
  for (const auto& z : d.visual) seqs.push_back(with_velocity(z));
  GaussianHmm hmm = GaussianHmm::initialise(seqs, states, 1);
  std::vector<Eigen::MatrixXd> gamma;
  hmm.baum_welch(seqs, iterations, &gamma);
  // Remapping: audio densities from the occupancy-weighted training audio.
  const Eigen::Index A = d.audio[0].cols();
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(states, A), sq = sum;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(states);
  for (std::size_t i = 0; i < seqs.size(); ++i) {
    w += gamma[i].colwise().sum().transpose();
    sum += gamma[i].transpose() * d.audio[i];
    sq += gamma[i].transpose() * d.audio[i].array().square().matrix();
  }
  Eigen::MatrixXd mean = sum.array().colwise() / w.array().max(1e-12);
  Eigen::MatrixXd var = (sq.array().colwise() / w.array().max(1e-12) - mean.array().square()).max(kVarFloor);
  return std::make_shared<VoicePuppetry>(std::move(hmm), std::move(mean), std::move(var));
}

}  // namespace

Eigen::MatrixXd GaussianHmm::emission(const Eigen::MatrixXd& x) const { return log_emission(x, mean, var); }

GaussianHmm GaussianHmm::initialise(const std::vector<Eigen::MatrixXd>& sequences, int states, std::uint64_t seed) {
  std::vector<Eigen::RowVectorXd> frames;
  for (const auto& s : sequences)
    for (Eigen::Index t = 0; t < s.rows(); ++t) frames.push_back(s.row(t));
  if (frames.size() < static_cast<std::size_t>(states)) throw InputError("voice-puppetry", "fewer frames than states");
  const Eigen::Index D = frames[0].size();
  std::mt19937_64 rng(seed);
  GaussianHmm h;
  h.mean.resize(states, D);
  for (int s = 0; s < states; ++s) h.mean.row(s) = frames[rng() % frames.size()];
  std::vector<int> label(frames.size());
  for (int it = 0; it < 10; ++it) {
    for (std::size_t f = 0; f < frames.size(); ++f) (h.mean.rowwise() - frames[f]).rowwise().squaredNorm().minCoeff(&label[f]);
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(states, D);
    Eigen::VectorXd n = Eigen::VectorXd::Zero(states);
    for (std::size_t f = 0; f < frames.size(); ++f) {
      sum.row(label[f]) += frames[f];
      n[label[f]] += 1;
    }
    for (int s = 0; s < states; ++s)
      if (n[s] > 0) h.mean.row(s) = sum.row(s) / n[s];
  }
  Eigen::RowVectorXd global = Eigen::RowVectorXd::Zero(D);
  for (const auto& f : frames) global += f.array().square().matrix();
  global /= static_cast<double>(frames.size());
  h.var = global.replicate(states, 1).array().max(kVarFloor);
  h.initial = Eigen::VectorXd::Constant(states, -std::log(states));
  h.transition = Eigen::MatrixXd::Constant(states, states, -std::log(states));
  return h;
}

std::vector<double> GaussianHmm::baum_welch(const std::vector<Eigen::MatrixXd>& sequences, int iterations,
                                            std::vector<Eigen::MatrixXd>* occupancy) {
  const Eigen::Index S = mean.rows(), D = mean.cols();
  std::vector<double> history;
  std::vector<Eigen::MatrixXd> gammas(sequences.size());
  for (int it = 0; it <= iterations; ++it) {
    double total = 0;
    Eigen::VectorXd init_acc = Eigen::VectorXd::Zero(S), occ = Eigen::VectorXd::Zero(S);
    Eigen::MatrixXd trans_acc = Eigen::MatrixXd::Constant(S, S, 1e-300);
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(S, D), sq = sum;
    const Eigen::MatrixXd A = transition.array().exp();
    for (std::size_t i = 0; i < sequences.size(); ++i) {
      const auto& x = sequences[i];
      const Eigen::Index T = x.rows();
      Eigen::MatrixXd le = emission(x);
      // Scaled forward-backward in the probability domain, emissions shifted per frame.
      Eigen::VectorXd shift = le.rowwise().maxCoeff();
      Eigen::MatrixXd b = (le.colwise() - shift).array().exp();
      Eigen::MatrixXd alpha(T, S), beta(T, S);
      Eigen::VectorXd c(T);
      alpha.row(0) = initial.array().exp().transpose() * b.row(0).array();
      c[0] = alpha.row(0).sum();
      alpha.row(0) /= c[0];
      for (Eigen::Index t = 1; t < T; ++t) {
        alpha.row(t) = (alpha.row(t - 1) * A).array() * b.row(t).array();
        c[t] = alpha.row(t).sum();
        alpha.row(t) /= c[t];
      }
      beta.row(T - 1).setOnes();
      for (Eigen::Index t = T - 2; t >= 0; --t) beta.row(t) = (A * (beta.row(t + 1).array() * b.row(t + 1).array()).matrix().transpose()).transpose() / c[t + 1];
      total += c.array().log().sum() + shift.sum();
      Eigen::MatrixXd g = alpha.array() * beta.array();
      g = g.array().colwise() / g.rowwise().sum().array();
      gammas[i] = g;
      init_acc += g.row(0).transpose();
      for (Eigen::Index t = 0; t + 1 < T; ++t)
        trans_acc.array() +=
            A.array() * (alpha.row(t).transpose() * (beta.row(t + 1).array() * b.row(t + 1).array()).matrix()).array() /
            c[t + 1];
      occ += g.colwise().sum().transpose();
      sum += g.transpose() * x;
      sq += g.transpose() * x.array().square().matrix();
    }
    history.push_back(total);
    if (it == iterations) break;
    initial = (init_acc.array() / init_acc.sum()).max(1e-300).log();
    transition = (trans_acc.array().colwise() / trans_acc.rowwise().sum().array()).log();
    for (Eigen::Index s = 0; s < S; ++s) {
      if (occ[s] < 1e-8) continue;  // an empty state keeps its parameters
      mean.row(s) = sum.row(s) / occ[s];
      var.row(s) = (sq.row(s) / occ[s] - mean.row(s).array().square().matrix()).array().max(kVarFloor);
    }
  }
  history.pop_back();  // the entry after the last update is not "before an iteration"
  if (occupancy) *occupancy = gammas;
  return history;
}

std::vector<int> GaussianHmm::viterbi(const Eigen::MatrixXd& le) const {
  const Eigen::Index T = le.rows(), S = le.cols();
  Eigen::MatrixXd delta(T, S);
  Eigen::MatrixXi back(T, S);
  delta.row(0) = initial.transpose() + le.row(0);
  for (Eigen::Index t = 1; t < T; ++t)
    for (Eigen::Index s = 0; s < S; ++s) {
      Eigen::Index arg;
      delta(t, s) = (delta.row(t - 1).transpose() + transition.col(s)).maxCoeff(&arg) + le(t, s);
      back(t, s) = static_cast<int>(arg);
    }
  std::vector<int> path(T);
  Eigen::Index last;
  delta.row(T - 1).maxCoeff(&last);
  path[T - 1] = static_cast<int>(last);
  for (Eigen::Index t = T - 1; t > 0; --t) path[t - 1] = back(t, path[t]);
  return path;
}

Eigen::MatrixXd most_likely_trajectory(const Eigen::MatrixXd& m, const Eigen::MatrixXd& v, const Eigen::MatrixXd& dm,
                                       const Eigen::MatrixXd& dv) {
  const Eigen::Index T = m.rows(), D = m.cols();
  Eigen::MatrixXd z(T, D);
  std::vector<double> diag(T), off(T), rhs(T);
  for (Eigen::Index d = 0; d < D; ++d) {
    // Normal equations: (1/v_t + 1/dv_t + 1/dv_{t+1}) z_t - z_{t-1}/dv_t - z_{t+1}/dv_{t+1}
    //                   = m_t/v_t + dm_t/dv_t - dm_{t+1}/dv_{t+1}   (terms absent at the ends).
    for (Eigen::Index t = 0; t < T; ++t) {
      diag[t] = 1 / v(t, d);
      rhs[t] = m(t, d) / v(t, d);
      if (t > 0) {
        diag[t] += 1 / dv(t, d);
        rhs[t] += dm(t, d) / dv(t, d);
      }
      if (t + 1 < T) {
        diag[t] += 1 / dv(t + 1, d);
        rhs[t] -= dm(t + 1, d) / dv(t + 1, d);
        off[t] = -1 / dv(t + 1, d);
      }
    }
    // Thomas algorithm (symmetric tridiagonal, diagonally dominant).
    for (Eigen::Index t = 1; t < T; ++t) {
      const double w = off[t - 1] / diag[t - 1];
      diag[t] -= w * off[t - 1];
      rhs[t] -= w * rhs[t - 1];
    }
    z(T - 1, d) = rhs[T - 1] / diag[T - 1];
    for (Eigen::Index t = T - 2; t >= 0; --t) z(t, d) = (rhs[t] - off[t] * z(t + 1, d)) / diag[t];
  }
  return z;
}

MethodPtr train_voice_puppetry(const MethodTrainingData& train, const MethodTrainingData& validation) {
  int best_states = 16;
  if (!validation.audio.empty()) {
    double best = std::numeric_limits<double>::infinity();
    for (int states : {8, 16, 32}) {
      auto vp = fit(train, states, 10);
      double e = 0;
      for (std::size_t i = 0; i < validation.audio.size(); ++i)
        e += mse(vp->predict(validation.audio[i], validation.phones[i], {}), validation.visual[i]);
      if (e < best) {
        best = e;
        best_states = states;
      }
    }
  }
  return fit(train, best_states, 10);
}

MethodPtr read_voice_puppetry(BinaryReader& r) {
  GaussianHmm h;
  r.matrix_into(h.initial);
  r.matrix_into(h.transition);
  r.matrix_into(h.mean);
  r.matrix_into(h.var);
  Eigen::MatrixXd am = r.matrix(), av = r.matrix();
  const auto S = h.mean.rows();
  if (S < 1 || h.initial.size() != S || h.transition.rows() != S || h.transition.cols() != S ||
      h.var.rows() != S || h.var.cols() != h.mean.cols() || h.mean.cols() % 2 || am.rows() != S ||
      av.rows() != S || av.cols() != am.cols() || (h.var.array() <= 0).any() || (av.array() <= 0).any())
    r.fail("has an inconsistent voice-puppetry HMM");
  return std::make_shared<VoicePuppetry>(std::move(h), std::move(am), std::move(av));
}

}  // namespace talkhead
