// params.csv, the table of AAM parameters that synth writes and `aam render` reads back: per
// frame the combined parameters c0..c{P-1}, the pose it is drawn at (pose_a, pose_b, pose_tx,
// pose_ty: x' = a x - b y + tx, y' = b x + a y + ty) and one last column, `state` (synthesis:
// the VLMM state of its labels) or `failed` (an AAM fit: 1 where no face was found). Written
// with 17 significant digits, so a double survives the round trip.
//
// Contract: read_params_csv() needs columns c0..c{P-1} for the given AAM (InputError naming
// the file otherwise); the pose columns are optional (no poses read: empty).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "face/aam.hpp"
#include "frontend/visual.hpp"

namespace talkhead {

// The header: c0..c{P-1}, the four pose columns, then `last` ("state" or "failed").
std::vector<std::string> params_columns(const AppearanceModel& aam, const std::string& last);

// An AAM fit's rows (params, pose, failed) and its 68 detected landmarks per frame (frame,
// point, x, y), as `aam fit` writes NAME.params.csv and NAME.landmarks.csv.
Eigen::MatrixXd fit_params_table(const SentenceFit& fit);
Eigen::MatrixXd fit_landmarks_table(const SentenceFit& fit);

struct ParamsTable {
  Eigen::MatrixXd params;          // frames x P
  std::vector<Similarity> poses;   // per frame, or empty when the file has no pose columns
};
ParamsTable read_params_csv(const std::filesystem::path& path, const AppearanceModel& aam);

}  // namespace talkhead
