#include "methods/method.hpp"

#include <algorithm>
#include <set>

#include "core/error.hpp"

namespace talkhead {

void SynthesisOptions::validate() const {
  if (!(lowpass_hz >= 0 && lowpass_hz < 12.5))
    throw InputError("options", "low-pass cutoff must be in [0, 12.5) Hz (0 = off; 12.5 Hz is the Nyquist rate)");
  if (iterations < 0) throw InputError("options", "iterations must be >= 0");
}

std::vector<std::string> phone_alphabet(const MethodTrainingData& data) {
  std::set<std::string> seen;
  for (const auto& s : data.phones) seen.insert(s.begin(), s.end());
  return {seen.begin(), seen.end()};
}

MethodTrainingData with_other_voices(const MethodTrainingData& d, std::size_t first, std::size_t end) {
  MethodTrainingData out;
  const bool copies = !d.other_voices.empty();
  for (int pass = 0; pass < (copies ? 2 : 1); ++pass)
    for (std::size_t i = first; i < end; ++i) {
      out.audio.push_back(pass ? d.other_voices.at(i) : d.audio.at(i));
      out.visual.push_back(d.visual.at(i));
      out.phones.push_back(d.phones.at(i));
    }
  return out;
}

void write_alphabet(BinaryWriter& w, const std::vector<std::string>& alphabet) {
  w.put<std::uint64_t>(alphabet.size());
  for (const auto& a : alphabet) w.put_string(a);
}

std::vector<std::string> read_alphabet(BinaryReader& r) {
  std::vector<std::string> alphabet(r.count(10000));
  for (auto& a : alphabet) a = r.string();
  return alphabet;
}

Eigen::Index leading_count(int n, Eigen::Index columns) {
  if (n < 0 || n > columns)
    throw InputError("network", "reads " + std::to_string(n) + " MFCC coefficients of " + std::to_string(columns));
  return n == 0 ? columns : n;
}

Eigen::MatrixXd leading_coefficients(const Eigen::MatrixXd& audio, int n) {
  return audio.leftCols(leading_count(n, audio.cols()));
}

int read_coefficient_count(BinaryReader& r) {
  const auto n = r.get<std::int32_t>();
  if (n < 1 || n > 1000) r.fail("has a bad MFCC coefficient count");
  return n;
}

void check_coefficients(int n, Eigen::Index columns) {
  if (n < 0 || n > columns)
    throw InputError("options", "the networks read 1.." + std::to_string(columns) + " MFCC coefficients (0: all), not " +
                                    std::to_string(n));
}

Eigen::MatrixXd frame_inputs(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones,
                             const std::vector<std::string>& alphabet, bool one_hot) {
  if (!one_hot) return audio;
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(phones.size(), alphabet.size() + 1);
  for (std::size_t t = 0; t < phones.size(); ++t) {
    auto it = std::lower_bound(alphabet.begin(), alphabet.end(), phones[t]);
    h(t, it == alphabet.end() || *it != phones[t] ? alphabet.size() : it - alphabet.begin()) = 1;
  }
  return h;
}

}  // namespace talkhead
