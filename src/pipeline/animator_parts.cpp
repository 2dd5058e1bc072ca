#include "pipeline/animator_parts.hpp"

#include <algorithm>
#include <iterator>

namespace talkhead {
namespace {

std::vector<std::string> params_header(const AppearanceModel& aam) {
  std::vector<std::string> header = numbered_columns("c", aam.params());
  for (const char* h : {"pose_a", "pose_b", "pose_tx", "pose_ty", "state"}) header.push_back(h);
  return header;
}

}  // namespace

void report_progress(const AnimateOptions& o, const std::string& stage, double fraction) {
  if (o.progress && !o.progress(stage, fraction)) throw Cancelled();
}

// The method asked for, or the model's best for labels of this origin.
std::pair<std::string, std::string> choose_method(const TalkingHeadModel& model, const std::string& asked,
                                                  LabelOrigin origin) {
  // An unknown name is TalkingHeadModel::animate's InputError("method", ...), listing the methods.
  if (!asked.empty()) return {asked, "--method"};
  const std::string why = model.method_scores().empty()
                              ? std::string("the paper's method (the model holds no validation scores)")
                              : std::string("best validation ACC with ") + to_string(origin) + " labels";
  return {model.default_method(origin), why};
}

void landmark_row(const AppearanceModel& aam, const Eigen::RowVectorXd& params, const Similarity& pose,
                  double* out) {
  const Shape s = pose.apply(aam.shape_of(params.transpose()));
  for (Eigen::Index i = 0; i < s.rows(); ++i) {
    out[2 * i] = s(i, 0);
    out[2 * i + 1] = s(i, 1);
  }
}

FrameTables::FrameTables(const AppearanceModel& aam, const std::filesystem::path& out_dir)
    : aam_(aam),
      params_(out_dir / "params.csv", params_header(aam), true),
      landmarks_(out_dir / "landmarks.csv", {"frame", "point", "x", "y"}),
      row_(static_cast<std::size_t>(std::max<Eigen::Index>(aam.params() + 5, 2 * static_cast<Eigen::Index>(aam.points().indices.size())))) {}

void FrameTables::add(const Eigen::RowVectorXd& params, const Similarity& pose, int state) {
  const auto P = static_cast<std::size_t>(params.size());
  Eigen::Map<Eigen::RowVectorXd>(row_.data(), params.size()) = params;
  const double tail[] = {pose.a, pose.b, pose.tx, pose.ty, static_cast<double>(state)};
  std::copy(std::begin(tail), std::end(tail), row_.begin() + static_cast<std::ptrdiff_t>(P));
  params_.row(row_.data(), P + 5);
  const auto& ids = aam_.points().indices;
  landmark_row(aam_, params, pose, row_.data());
  for (std::size_t i = 0; i < ids.size(); ++i)
    landmarks_.row({static_cast<double>(frame_), static_cast<double>(ids[i]), row_[2 * i], row_[2 * i + 1]});
  ++frame_;
}

void FrameTables::commit() {
  params_.commit();
  landmarks_.commit();
}

}  // namespace talkhead
