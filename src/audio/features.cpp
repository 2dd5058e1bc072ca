#include "audio/features.hpp"

#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"

namespace talkhead {

FeatureMatrix mfcc_of_media(const std::filesystem::path& media, const Mfcc& mfcc) {
  Audio audio = decode_audio(media, mfcc.options().sample_rate);
  std::size_t frames = 0;
  try {
    frames = decode_video(media, {1.0 / mfcc.options().hop_s, false}).frames.size();
  } catch (const InputError& e) {
    if (e.problem().find("no decodable video") == std::string::npos) throw;
    frames = mfcc.frames_for(audio);
  }
  return mfcc.compute(audio, frames, media.string());
}

void write_feature_csv(const std::filesystem::path& path, const FeatureMatrix& f, const std::string& prefix) {
  std::ostringstream out;
  out.precision(9);
  for (Eigen::Index c = 0; c < f.cols(); ++c) out << (c ? "," : "") << prefix << c;
  out << '\n';
  for (Eigen::Index r = 0; r < f.rows(); ++r) {
    for (Eigen::Index c = 0; c < f.cols(); ++c) out << (c ? "," : "") << f(r, c);
    out << '\n';
  }
  write_file_atomic(path, out.str());
}

FeatureMatrix read_feature_csv(const std::filesystem::path& path) {
  const std::string file = path.string();
  auto lines = lines_of(read_file(path));
  if (lines.empty()) throw InputError(file, "empty file");
  std::vector<std::vector<double>> rows;
  std::size_t first = parse_double(split(lines[0], ',')[0]) ? 0 : 1;  // optional header
  for (std::size_t i = first; i < lines.size(); ++i) {
    if (trim(lines[i]).empty()) continue;
    auto fields = split(lines[i], ',');
    std::vector<double> row;
    for (auto& f : fields) {
      auto v = parse_double(f);
      if (!v) throw InputError(file, "line " + std::to_string(i + 1) + ": '" + trim(f) + "' is not a finite number");
      row.push_back(*v);
    }
    if (!rows.empty() && row.size() != rows[0].size())
      throw InputError(file, "line " + std::to_string(i + 1) + ": " + std::to_string(row.size()) +
                                 " columns, expected " + std::to_string(rows[0].size()));
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw InputError(file, "no data rows");
  FeatureMatrix m(rows.size(), rows[0].size());
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t c = 0; c < rows[r].size(); ++c) m(r, c) = rows[r][c];
  return m;
}

}  // namespace talkhead
