// The SGPDM's slow test: 300 optimiser iterations on synthetic sequences (about 17 s).
#include <gtest/gtest.h>

#include "gp/sgpdm.hpp"
#include "synthetic.hpp"

using namespace talkhead;
using namespace talkhead::gp;
using namespace talkhead::gp::synthetic;

TEST(Sgpdm, PredictsHeldOutVisualFromAudioOnSyntheticData) {
  std::mt19937 rng(1234);
  Matrix Ay = random_matrix(rng, 20, 3, 1.2), Az = random_matrix(rng, 30, 3, 1.2);
  Synthetic train = make_synthetic(5, 30, 1, Ay, Az);
  Synthetic test = make_synthetic(3, 30, 2, Ay, Az);
  SgpdmOptions o;
  o.latent_dim = 2;
  o.optimise.max_iterations = 300;
  TrainReport report;
  Sgpdm m = Sgpdm::train(train.Y, train.Z, train.lengths, o, "synthetic", &report);
  EXPECT_LT(report.final_objective, report.initial_objective);
  for (int q = 0; q < 3; ++q) {
    Matrix Yq = test.Y.middleRows(q * 30, 30), Zq = test.Z.middleRows(q * 30, 30);
    Matrix X0(30, 2);
    for (int t = 0; t < 30; ++t) X0.row(t) = m.nearest_latent(Yq.row(t).transpose()).transpose();
    Matrix X = m.optimise_sequence(Yq, X0);
    Matrix Zhat(30, 30);
    for (int t = 0; t < 30; ++t) Zhat.row(t) = m.predict_visual(X.row(t).transpose()).transpose();
    EXPECT_GE(mean_correlation(Zhat, Zq), 0.9) << "sequence " << q;
  }
}

