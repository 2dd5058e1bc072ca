#include <gtest/gtest.h>
#include <omp.h>

#include <fstream>

#include "model/talking_head.hpp"
#include "mini_training.hpp"
#include "test_paths.hpp"

using namespace talkhead;

extern "C" void openblas_set_num_threads(int);

namespace {
std::string bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
}  // namespace

// Training and synthesis give bit-identical results with one thread and with two, for OpenMP
// and OpenBLAS alike (and on a second run): every parallel loop writes per-item results
// combined in a fixed order, and BLAS runs serially inside them and wherever a threaded BLAS
// would round differently (ridge baselines, AAM fits).
TEST(Determinism, SameModelFileAndSynthesisForAnyThreadCount) {
  const auto [data, media] = test::mini_training(6);
  TrainOptions o = test::quick_train_options();
  auto dir = test::temp_dir("determinism");
  const int threads = omp_get_max_threads();
  std::vector<std::string> files;
  std::vector<Eigen::MatrixXd> outputs;
  for (int n : {1, 2, 2}) {
    omp_set_num_threads(n);
    openblas_set_num_threads(n);
    TalkingHeadModel m = TalkingHeadModel::train(data, media, o, Cache());
    const auto path = dir / std::string("m").append(std::to_string(files.size())).append(".thm");
    m.save(path);
    files.push_back(bytes_of(path));
    outputs.push_back(m.synthesize(data[0].audio, data[0].labels, {}).features);
  }
  omp_set_num_threads(threads);
  openblas_set_num_threads(threads);
  EXPECT_TRUE(files[0] == files[1]) << "1 vs 2 threads: model files differ";
  EXPECT_TRUE(files[1] == files[2]) << "two runs: model files differ";
  EXPECT_EQ(outputs[0], outputs[1]);
  EXPECT_EQ(outputs[1], outputs[2]);
}
