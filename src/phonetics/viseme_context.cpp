#include "phonetics/viseme_context.hpp"

#include <algorithm>

#include "phonetics/phones.hpp"

namespace talkhead {

std::vector<int> context_offsets(int half_width, int step) {
  std::vector<int> out;
  if (half_width == 0) return out;
  for (int o = -half_width; o <= half_width; o += step) out.push_back(o);
  return out;
}

Eigen::MatrixXd viseme_context(const std::vector<std::string>& phones, const std::vector<int>& offsets) {
  const auto T = static_cast<Eigen::Index>(phones.size());
  const auto V = static_cast<Eigen::Index>(viseme_classes().size());
  std::vector<int> viseme(phones.size());
  for (std::size_t t = 0; t < phones.size(); ++t)
    viseme[t] = viseme_of(is_phone(phones[t]) ? phones[t] : std::string("SIL"));
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(T, V * static_cast<Eigen::Index>(offsets.size()));
  for (Eigen::Index t = 0; t < T; ++t)
    for (std::size_t j = 0; j < offsets.size(); ++j)
      out(t, V * static_cast<Eigen::Index>(j) + viseme[std::clamp<Eigen::Index>(t + offsets[j], 0, T - 1)]) = 1.0;
  return out;
}

}  // namespace talkhead
