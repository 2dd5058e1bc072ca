#include "cues/ovr_visemes.hpp"

#include <algorithm>
#include <map>

#include "core/error.hpp"

namespace talkhead {

const std::array<const char*, kOvrVisemes>& ovr_viseme_names() {
  static const std::array<const char*, kOvrVisemes> names = {"sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS",
                                                             "nn",  "RR", "aa", "E",  "I",  "O",  "U"};
  return names;
}

int viseme_of_phone(const std::string& phone) {
  static const std::map<std::string, int> table = {
      {"SIL", 0}, {"P", 1},   {"B", 1},   {"M", 1},   {"F", 2},   {"V", 2},   {"TH", 3},  {"DH", 3},
      {"T", 4},   {"D", 4},   {"K", 5},   {"G", 5},   {"NG", 5},  {"CH", 6},  {"JH", 6},  {"SH", 6},
      {"ZH", 6},  {"S", 7},   {"Z", 7},   {"N", 8},   {"L", 8},   {"R", 9},   {"ER", 9},  {"AA", 10},
      {"AE", 10}, {"AH", 10}, {"AW", 10}, {"AY", 10}, {"EH", 11}, {"EY", 11}, {"IH", 12}, {"IY", 12},
      {"Y", 12},  {"AO", 13}, {"OW", 13}, {"OY", 13}, {"UH", 14}, {"UW", 14}, {"W", 14},  {"HH", -1}};
  const auto it = table.find(phone);
  return it == table.end() ? 0 : it->second;
}

std::vector<VisemeCue> viseme_cues(const PhoneAlignment& phones, double duration) {
  if (!(duration > 0)) throw InputError("cues", "the audio has no duration");
  std::vector<VisemeCue> out;
  auto add = [&](double a, double b, int v) {
    if (b <= a) return;
    if (!out.empty() && out.back().viseme == v) out.back().end = b;
    else out.push_back({a, b, v});
  };
  double t = 0;
  for (std::size_t k = 0; k < phones.size(); ++k) {
    const double a = std::clamp(phones[k].start, t, duration), b = std::clamp(phones[k].end, t, duration);
    int v = viseme_of_phone(phones[k].phone);
    for (std::size_t n = k + 1; v < 0; ++n) v = n < phones.size() ? viseme_of_phone(phones[n].phone) : 0;
    add(t, a, 0);
    add(a, b, v);
    t = std::max(t, b);
  }
  add(t, duration, 0);
  return out;
}

Eigen::MatrixXd viseme_weights(const std::vector<VisemeCue>& cues, std::size_t frames, double fps) {
  const auto n = static_cast<Eigen::Index>(frames);
  Eigen::MatrixXd cover = Eigen::MatrixXd::Zero(n, kOvrVisemes);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double a = static_cast<double>(k) / fps, b = static_cast<double>(k + 1) / fps;
    for (const auto& c : cues) cover(k, c.viseme) += std::max(0.0, std::min(b, c.end) - std::max(a, c.start));
    const double total = cover.row(k).sum();
    if (total > 0) cover.row(k) /= total;
    else cover(k, 0) = 1.0;  // past the audio's end: silence
  }
  Eigen::MatrixXd out(n, kOvrVisemes);
  for (Eigen::Index k = 0; k < n; ++k)
    out.row(k) = 0.25 * cover.row(std::max<Eigen::Index>(k - 1, 0)) + 0.5 * cover.row(k) +
                 0.25 * cover.row(std::min<Eigen::Index>(k + 1, n - 1));
  return out;
}

}  // namespace talkhead
