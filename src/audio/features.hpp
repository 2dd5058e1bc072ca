// Audio features of one media file, frame-aligned with its video.
#pragma once
#include <filesystem>

#include "audio/mfcc.hpp"

namespace talkhead {

// MFCC of `media`, one row per video frame (25 Hz video decoded for its frame count), or
// ceil(duration/hop) rows for audio-only media. Throws InputError naming the file.
FeatureMatrix mfcc_of_media(const MediaSource& media, const Mfcc& mfcc);

// Frames in context: row t is [f(t-k), ..., f(t), ..., f(t+k)] (D * (2k+1) columns), frame
// indices clamped at the ends. k = 0 returns f. Requires f.rows() >= 1 and k >= 0.
Eigen::MatrixXd stack_context(const Eigen::MatrixXd& f, int k);

// Writes a feature matrix as CSV with a header row c0..cN-1, atomically.
void write_feature_csv(const std::filesystem::path& path, const FeatureMatrix& features, const std::string& prefix);
// Reads such a CSV; throws InputError on a ragged, non-numeric or non-finite table.
FeatureMatrix read_feature_csv(const std::filesystem::path& path);

}  // namespace talkhead
