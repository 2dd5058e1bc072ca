// Turning parameters back into pictures: AAM faces on a background frame, side-by-side
// comparisons, PNG stills and parameter plots.
//
// Contract: every function leaves its inputs untouched and returns new images of the
// background's size; write_png writes atomically and throws InputError naming the file.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "face/aam.hpp"

namespace talkhead {

// One frame per row of `params`, each the background with the AAM face of that row painted at
// poses[k] (poses.size() == params.rows(), or one pose for every frame).
std::vector<RgbImage> render_faces(const AppearanceModel& aam, const Eigen::MatrixXd& params,
                                   const std::vector<Similarity>& poses, const RgbImage& background);

// Left and right images next to each other (heights must match).
RgbImage side_by_side(const RgbImage& left, const RgbImage& right);

void write_png(const std::filesystem::path& path, const RgbImage& image);

// A line plot of columns of `series` over frames: one panel per column, `a` solid and `b`
// dashed (b may be empty), with the given legend names.
RgbImage plot_series(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, int columns, const std::string& name_a,
                     const std::string& name_b);

}  // namespace talkhead
