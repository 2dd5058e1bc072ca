#include "methods/baseline.hpp"

#include <algorithm>
#include <set>

namespace talkhead {

std::vector<std::string> phone_alphabet(const BaselineData& data) {
  std::set<std::string> seen;
  for (const auto& s : data.phones) seen.insert(s.begin(), s.end());
  return {seen.begin(), seen.end()};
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
