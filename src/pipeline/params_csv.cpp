#include "pipeline/params_csv.hpp"

#include "core/csv.hpp"
#include "core/error.hpp"

namespace talkhead {

std::vector<std::string> params_columns(const AppearanceModel& aam, const std::string& last) {
  std::vector<std::string> header = numbered_columns("c", aam.params());
  for (const char* h : {"pose_a", "pose_b", "pose_tx", "pose_ty"}) header.push_back(h);
  header.push_back(last);
  return header;
}

Eigen::MatrixXd fit_params_table(const SentenceFit& f) {
  Eigen::MatrixXd t(f.params.rows(), f.params.cols() + 5);
  t.leftCols(f.params.cols()) = f.params;
  for (Eigen::Index k = 0; k < f.params.rows(); ++k) {
    const auto& p = f.poses[k];
    t.row(k).tail(5) << p.a, p.b, p.tx, p.ty, f.failed[k] ? 1.0 : 0.0;
  }
  return t;
}

Eigen::MatrixXd fit_landmarks_table(const SentenceFit& f) {
  Eigen::MatrixXd t(f.landmarks68.size() * 68, 4);
  for (std::size_t k = 0; k < f.landmarks68.size(); ++k)
    for (int i = 0; i < 68; ++i) t.row(k * 68 + i) << k, i, f.landmarks68[k](i, 0), f.landmarks68[k](i, 1);
  return t;
}

ParamsTable read_params_csv(const std::filesystem::path& path, const AppearanceModel& aam) {
  const CsvTable table = read_csv(path);
  const int first = table.column("c0");
  if (first < 0 || table.values.cols() < first + aam.params())
    throw InputError(path.string(), "needs columns c0..c" + std::to_string(aam.params() - 1) + " for this model");
  ParamsTable out;
  out.params = table.values.middleCols(first, aam.params());
  const int pa = table.column("pose_a");
  if (pa >= 0 && table.values.cols() >= pa + 4)
    for (Eigen::Index k = 0; k < table.values.rows(); ++k)
      out.poses.push_back({table.values(k, pa), table.values(k, pa + 1), table.values(k, pa + 2), table.values(k, pa + 3)});
  return out;
}

}  // namespace talkhead
