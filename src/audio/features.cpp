#include "audio/features.hpp"

#include "core/csv.hpp"

#include <algorithm>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"

namespace talkhead {

Eigen::MatrixXd stack_context(const Eigen::MatrixXd& f, int k) {
  const Eigen::Index T = f.rows(), D = f.cols();
  Eigen::MatrixXd out(T, D * (2 * k + 1));
  for (Eigen::Index t = 0; t < T; ++t)
    for (int j = -k; j <= k; ++j) out.block(t, D * (j + k), 1, D) = f.row(std::clamp<Eigen::Index>(t + j, 0, T - 1));
  return out;
}

FeatureMatrix mfcc_of_media(const MediaSource& media, const Mfcc& mfcc) {
  Audio audio = decode_audio(media, mfcc.options().sample_rate);
  return mfcc.compute(audio, media_frame_count(media, audio.duration(), 1.0 / mfcc.options().hop_s), media.name());
}

void write_feature_csv(const std::filesystem::path& path, const FeatureMatrix& f, const std::string& prefix) {
  write_csv(path, numbered_columns(prefix, f.cols()), f);
}

FeatureMatrix read_feature_csv(const std::filesystem::path& path) { return read_csv(path).values; }

}  // namespace talkhead
