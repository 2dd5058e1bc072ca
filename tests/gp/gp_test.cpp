#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/binary.hpp"
#include "core/error.hpp"
#include "gp/lapack.hpp"
#include "gp/objective.hpp"
#include "gp/optimise.hpp"
#include "gp/predictor.hpp"
#include "gp/sgpdm.hpp"
#include "gp/sparse_objective.hpp"
#include "synthetic.hpp"
#include "test_paths.hpp"

using namespace talkhead;
using namespace talkhead::gp;
using namespace talkhead::gp::synthetic;

namespace {


// Largest relative error of the analytic gradient against central differences over the
// index range [from, to).
double gradient_error(const Objective& f, const Vector& p, Eigen::Index from, Eigen::Index to) {
  Vector g;
  f(p, g);
  double worst = 0;
  for (Eigen::Index i = from; i < to; ++i) {
    double h = 1e-5 * std::max(1.0, std::abs(p[i]));
    Vector a = p, b = p, tmp;
    a[i] += h;
    b[i] -= h;
    double num = (f(a, tmp) - f(b, tmp)) / (2 * h);
    worst = std::max(worst, std::abs(num - g[i]) / std::max(1.0, std::abs(num)));
  }
  return worst;
}

struct Problem {
  Matrix Y, Z, X;
  ObsParams py, pz;
};

Problem random_problem(std::mt19937& rng, int N, int d) {
  Problem p;
  p.Y = random_matrix(rng, N, 4);
  p.Z = random_matrix(rng, N, 3);
  p.X = random_matrix(rng, N, d, 0.7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (ObsParams* o : {&p.py, &p.pz}) {
    o->log_alpha = u(rng);
    o->log_gamma = u(rng);
    o->log_beta = 2.0 + u(rng);
  }
  p.py.log_w = Vector::Constant(4, 0.1);
  p.pz.log_w = Vector::Constant(3, -0.2);
  p.py.log_w[1] = 0.3;
  return p;
}

// A small synthetic problem (the audio and visual maps drawn from `seed`) and quick options.
struct SmallProblem {
  Synthetic s;
  SgpdmOptions o;
};
SmallProblem small_problem(unsigned seed, int sequences, int length, int iterations = 20) {
  std::mt19937 rng(seed);
  Matrix Ay = random_matrix(rng, 20, 3), Az = random_matrix(rng, 30, 3);
  SmallProblem p{make_synthetic(sequences, length, 3, Ay, Az), {}};
  p.o.latent_dim = 2;
  p.o.optimise.max_iterations = iterations;
  return p;
}

// Expects Sgpdm::read to refuse an SGPDM record (current version) of `payload`, saying `problem`.
void expect_refused(const std::string& payload, const std::string& problem) {
  const char magic[8] = {'T', 'H', 'S', 'G', 'P', 'D', 'M', '\0'};
  std::string record;
  write_record(record, magic, 4, payload);
  std::size_t pos = 0;
  try {
    Sgpdm::read(record, pos, "hostile.sgpdm");
    ADD_FAILURE() << "read a record that should say '" << problem << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
  }
}

}  // namespace

class SgpdmGradient : public ::testing::TestWithParam<std::tuple<bool, std::vector<int>, double>> {};

TEST_P(SgpdmGradient, MatchesFiniteDifferencesForEveryParameterGroup) {
  auto [dynamics, lengths, linear] = GetParam();
  std::mt19937 rng(42);
  int N = 0;
  for (int l : lengths) N += l;
  const int d = 3;
  Problem pr = random_problem(rng, N, d);
  DynamicsParams dyn;
  dyn.enabled = dynamics;
  dyn.linear = linear;
  dyn.noise = 0.05;
  SgpdmObjective obj(pr.Y, pr.Z, SequenceLayout(lengths), d, dyn);
  Vector p = obj.pack(pr.X, pr.py, pr.pz);
  Objective f = std::cref(obj);
  const Eigen::Index nx = N * d;
  EXPECT_LT(gradient_error(f, p, 0, nx), 1e-5) << "latent X";
  EXPECT_LT(gradient_error(f, p, nx, nx + 3), 1e-5) << "audio kernel";
  EXPECT_LT(gradient_error(f, p, nx + 3, nx + 7), 1e-5) << "audio scales W";
  EXPECT_LT(gradient_error(f, p, nx + 7, nx + 10), 1e-5) << "visual kernel";
  EXPECT_LT(gradient_error(f, p, nx + 10, nx + 13), 1e-5) << "visual scales W";
}

INSTANTIATE_TEST_SUITE_P(Cases, SgpdmGradient,
                         ::testing::Values(std::make_tuple(false, std::vector<int>{12}, 0.0),
                                           std::make_tuple(true, std::vector<int>{12}, 0.0),
                                           std::make_tuple(true, std::vector<int>{5, 4, 1, 6}, 0.0),
                                           std::make_tuple(true, std::vector<int>{7, 8}, 0.3)));

// The sparse bound's analytic gradient against central differences, for the latent points,
// the inducing points and every hyperparameter, with and without dynamics.
TEST(SparseSgpdm, GradientMatchesFiniteDifferencesForEveryParameterGroup) {
  for (bool dynamics : {false, true}) {
    std::mt19937 rng(43);
    const std::vector<int> lengths{7, 6, 1};
    const int N = 14, d = 2, M = 5;
    Problem pr = random_problem(rng, N, d);
    Matrix U = random_matrix(rng, M, d, 0.7);
    DynamicsParams dyn;
    dyn.enabled = dynamics;
    dyn.noise = 0.05;
    SparseSgpdmObjective obj(pr.Y, pr.Z, SequenceLayout(lengths), d, M, dyn);
    Vector p = obj.pack(pr.X, U, pr.py, pr.pz);
    Objective f = std::cref(obj);
    const Eigen::Index nx = N * d, nu = nx + M * d;
    EXPECT_LT(gradient_error(f, p, 0, nx), 1e-5) << "latent X, dynamics " << dynamics;
    EXPECT_LT(gradient_error(f, p, nx, nu), 1e-5) << "inducing U, dynamics " << dynamics;
    EXPECT_LT(gradient_error(f, p, nu, nu + 3), 1e-5) << "audio kernel";
    EXPECT_LT(gradient_error(f, p, nu + 3, nu + 7), 1e-5) << "audio scales W";
    EXPECT_LT(gradient_error(f, p, nu + 7, nu + 10), 1e-5) << "visual kernel";
    EXPECT_LT(gradient_error(f, p, nu + 10, nu + 13), 1e-5) << "visual scales W";
  }
}

// With the inducing points at the training points, Q_nn = K_nn: the bound is the exact
// objective, and so is its gradient for X (which then moves U as well).
TEST(SparseSgpdm, EqualsTheExactObjectiveWhenTheInducingPointsAreTheData) {
  std::mt19937 rng(44);
  const std::vector<int> lengths{6, 6};
  const int N = 12, d = 2;
  Problem pr = random_problem(rng, N, d);
  pr.X *= 3.0;  // well separated, so that K_mm's jitter is negligible
  DynamicsParams dyn;
  dyn.noise = 0.05;
  SgpdmObjective exact(pr.Y, pr.Z, SequenceLayout(lengths), d, dyn);
  SparseSgpdmObjective sparse(pr.Y, pr.Z, SequenceLayout(lengths), d, N, dyn);
  Vector ge, gs;
  const double fe = exact(exact.pack(pr.X, pr.py, pr.pz), ge);
  const double fs = sparse(sparse.pack(pr.X, pr.X, pr.py, pr.pz), gs);
  EXPECT_NEAR(fs, fe, 1e-4 * std::abs(fe));
  const Eigen::Index nx = N * d;
  Vector both = gs.head(nx) + gs.segment(nx, nx);  // X and U move together
  EXPECT_LT((both - ge.head(nx)).norm(), 1e-3 * ge.head(nx).norm());
  EXPECT_LT((gs.tail(13) - ge.tail(13)).norm(), 1e-3 * ge.tail(13).norm());  // hyperparameters
  // Fewer inducing points can only lower the bound: the negated bound is larger.
  SparseSgpdmObjective fewer(pr.Y, pr.Z, SequenceLayout(lengths), d, 4, dyn);
  Matrix U = pr.X.topRows(4);
  EXPECT_GT(fewer(fewer.pack(pr.X, U, pr.py, pr.pz), gs), fe);
}

TEST(GpPredictor, NllGradientMatchesFiniteDifferences) {
  std::mt19937 rng(5);
  Matrix X = random_matrix(rng, 15, 3), T = random_matrix(rng, 15, 4);
  for (double linear : {0.0, 0.2}) {
    GpPredictor gp(X, T, 1.3, 0.8, 0.05, linear);
    Vector target = random_matrix(rng, 4, 1);
    Objective fx = [&](const Vector& x, Vector& g) {
      g.setZero(3);
      return gp.nll(x, target, &g, nullptr);
    };
    Vector x0 = random_matrix(rng, 3, 1, 0.5);
    EXPECT_LT(gradient_error(fx, x0, 0, 3), 1e-5);
    Objective ft = [&](const Vector& t, Vector& g) {
      g.setZero(4);
      return gp.nll(x0, t, nullptr, &g);
    };
    EXPECT_LT(gradient_error(ft, target, 0, 4), 1e-5);
  }
}

TEST(GpPredictor, InterpolatesTrainingTargetsWithLowNoise) {
  std::mt19937 rng(9);
  Matrix X = random_matrix(rng, 20, 2, 3.0), T = random_matrix(rng, 20, 3);  // well separated
  GpPredictor gp(X, T, 1.0, 1.0, 1e-6);
  for (int i = 0; i < 20; i += 5) {
    EXPECT_LT((gp.mean(X.row(i).transpose()) - T.row(i).transpose()).norm(), 1e-3);
    EXPECT_LT(gp.variance(X.row(i).transpose()), 1e-4);
  }
}

TEST(Optimisers, BothMinimiseTheRosenbrockFunction) {
  Objective rosen = [](const Vector& x, Vector& g) {
    g.resize(2);
    g[0] = -400 * x[0] * (x[1] - x[0] * x[0]) - 2 * (1 - x[0]);
    g[1] = 200 * (x[1] - x[0] * x[0]);
    return 100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2);
  };
  for (Optimiser o : {Optimiser::scg, Optimiser::lbfgs}) {
    Vector x(2);
    x << -1.2, 1.0;
    OptimiseResult r = minimise(o, rosen, x, {2000, 1e-14, 1e-12});
    EXPECT_NEAR(x[0], 1.0, 1e-3);
    EXPECT_NEAR(x[1], 1.0, 2e-3);
    EXPECT_LT(r.f, 1e-6);
  }
}

// Where an objective's gradient is not finite (a kernel matrix that failed to factor, say)
// SCG must not step: it used to accept such a point and then stall there, every later
// direction NaN, for all its iterations.
TEST(Optimisers, ScgStepsOnlyToPointsWithAFiniteGradient) {
  int bad_calls = 0;
  auto bad = [](const Vector& x) { return (x.array() > 0.0 && x.array() < 0.6).any(); };
  Objective f = [&](const Vector& x, Vector& g) {
    g = 4 * (x.array() - 1).cube().matrix();  // sum (x - 1)^4 from -5: the band lies on the way
    if (bad(x)) {
      g.setConstant(std::numeric_limits<double>::quiet_NaN());
      ++bad_calls;
    }
    return (x.array() - 1).pow(4).sum();
  };
  Vector x = Vector::Constant(3, -5.0);
  const OptimiseResult r = minimise(Optimiser::scg, f, x, {500, 1e-12, 1e-14});
  EXPECT_GT(bad_calls, 0) << "the test never reached the region it is about";
  EXPECT_TRUE(x.allFinite());
  EXPECT_FALSE(bad(x)) << x.transpose();
  EXPECT_LT(r.f, 3 * 1.01);  // at the band's near edge, x = 0 (f = 3), from f(-5) = 3888
  EXPECT_LT(r.iterations, 500);  // converged there, not stalled
}

TEST(InverseSpd, AddsJitterOnlyWhenNeededAndInverts) {
  Matrix inv;
  double logdet, jitter;
  Matrix K(2, 2);
  K << 4, 1, 1, 3;
  ASSERT_TRUE(inverse_spd(K, inv, &logdet, &jitter));
  EXPECT_EQ(jitter, 0.0);
  EXPECT_NEAR(logdet, std::log(11.0), 1e-12);
  EXPECT_LT((K * inv - Matrix::Identity(2, 2)).norm(), 1e-12);
  EXPECT_TRUE(inverse_spd(Matrix::Ones(4, 4), inv, &logdet, &jitter));
  EXPECT_GT(jitter, 0.0);
  EXPECT_FALSE(inverse_spd(-Matrix::Identity(2, 2), inv, &logdet, &jitter));
}

TEST(Sgpdm, SaveLoadRoundTripAndDamagedFiles) {
  auto [s, o] = small_problem(77, 2, 15);
  Sgpdm m = Sgpdm::train(s.Y, s.Z, s.lengths, o, "x");
  auto dir = test::temp_dir("gp");
  m.save(dir / "m.sgpdm");
  Sgpdm back = Sgpdm::load(dir / "m.sgpdm");
  Vector x = m.latent().row(3).transpose();
  EXPECT_EQ((back.predict_visual(x) - m.predict_visual(x)).norm(), 0.0);
  // Inference runs with the optimiser it was trained with: it is stored.
  o.optimiser = Optimiser::scg;
  const Sgpdm scg = Sgpdm::train(s.Y, s.Z, s.lengths, o, "x");
  scg.save(dir / "scg.sgpdm");
  const Sgpdm scg_back = Sgpdm::load(dir / "scg.sgpdm");
  EXPECT_EQ(scg_back.options().optimiser, Optimiser::scg);
  const Vector y = s.Y.row(4).transpose();
  EXPECT_EQ(scg_back.optimise_point(y, x), scg.optimise_point(y, x));
  std::string bytes;
  m.write(bytes);
  for (std::size_t cut : {0ul, 5ul, 30ul, bytes.size() / 2, bytes.size() - 1}) {
    std::size_t pos = 0;
    EXPECT_THROW(Sgpdm::read(bytes.substr(0, cut), pos, "cut"), InputError) << cut;
  }
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x40;
  std::size_t pos = 0;
  EXPECT_THROW(Sgpdm::read(flipped, pos, "flipped"), InputError);
  std::string newer = bytes;
  newer[8] = 5;
  pos = 0;
  EXPECT_THROW(Sgpdm::read(newer, pos, "newer"), InputError);
  // A consistent checksum over a payload with a byte after its last field is refused too.
  expect_refused(bytes.substr(20, bytes.size() - 28) + "x", "bytes after its last field");
}

TEST(Sgpdm, FirstPointPriorIsCentredOnTheTrainingRunsFirstPoints) {
  auto [s, o] = small_problem(78, 4, 12);
  const Sgpdm m = Sgpdm::train(s.Y, s.Z, s.lengths, o, "x");
  Vector mean = Vector::Zero(2);
  for (int k = 0, row = 0; k < 4; row += s.lengths[k++]) mean += m.latent().row(row).transpose() / 4.0;
  Vector g = Vector::Zero(2);
  EXPECT_NEAR(m.first_point_nll(mean, &g), 0.0, 1e-12);  // its minimum: the runs' mean start
  EXPECT_LT(g.norm(), 1e-9);
  const Vector x = mean + Vector::Constant(2, 0.3);
  g.setZero();
  m.first_point_nll(x, &g);
  for (int i = 0; i < 2; ++i) {
    Vector a = x, b = x;
    a[i] += 1e-6;
    b[i] -= 1e-6;
    EXPECT_NEAR(g[i], (m.first_point_nll(a, nullptr) - m.first_point_nll(b, nullptr)) / 2e-6, 1e-5);
  }
  // The prior pulls a point problem's answer towards the runs' mean start.
  const Vector y = s.Y.row(30).transpose();
  const Vector far = mean + Vector::Constant(2, 3.0);
  const Vector free = m.optimise_point(y, far, nullptr, 50, false);
  const Vector held = m.optimise_point(y, far, nullptr, 50, true);
  EXPECT_LT((held - mean).norm(), (free - mean).norm());
  // A round trip keeps it (it is derived from the stored latent points and run lengths).
  std::string bytes;
  m.write(bytes);
  std::size_t pos = 0;
  EXPECT_EQ(Sgpdm::read(bytes, pos, "x").first_point_nll(x, nullptr), m.first_point_nll(x, nullptr));
}

TEST(BackConstraint, GradientOfTheWeightsMatchesFiniteDifferences) {
  std::mt19937 rng(79);
  Problem pr = random_problem(rng, 14, 2);
  SgpdmObjective objective(pr.Y, pr.Z, SequenceLayout({8, 6}), 2, DynamicsParams{});
  const BackConstraint b = BackConstraint::over(pr.Y);
  const Objective inner = std::cref(objective);
  const Objective f = b.constrain(inner, 2);
  const Vector q = objective.pack(random_matrix(rng, 14, 2, 0.5), pr.py, pr.pz);
  EXPECT_LT(gradient_error(f, q, 0, q.size()), 1e-5);
  // Its value is the inner objective at X = K A.
  Matrix A, X;
  ObsParams y, z;
  objective.unpack(q, A, y, z);
  Vector g;
  EXPECT_DOUBLE_EQ(f(q, g), objective(objective.pack(b.latent(A), y, z), g));
}

TEST(Sgpdm, BackConstrainedLatentPointsAreTheirAudiosMapping) {
  auto [s, o] = small_problem(80, 3, 12, 30);
  o.back_constraints = true;
  const Sgpdm m = Sgpdm::train(s.Y, s.Z, s.lengths, o, "x");
  ASSERT_TRUE(m.back_constraint().enabled());
  // x_i = k(y_i, Y) A: a training frame's audio maps onto its own latent point.
  for (int i : {0, 7, 20, 35}) {
    const Vector x = m.start_latent(s.Y.row(i).transpose());
    EXPECT_LT((x - m.latent().row(i).transpose()).norm(), 1e-8 * (1 + x.norm())) << i;
  }
  EXPECT_TRUE(m.latent().allFinite());
  std::string bytes;
  m.write(bytes);
  std::size_t pos = 0;
  const Sgpdm back = Sgpdm::read(bytes, pos, "x");
  const Vector y = s.Y.row(5).transpose() * 1.1;
  EXPECT_EQ(back.start_latent(y), m.start_latent(y));
  EXPECT_TRUE(back.options().back_constraints);
  o.inducing = 10;
  EXPECT_THROW(o.validate(), InputError);
}

TEST(Sgpdm, BadTrainingInputsAreErrors) {
  Matrix Y = Matrix::Random(10, 3), Z = Matrix::Random(10, 2);
  SgpdmOptions o;
  o.latent_dim = 2;
  EXPECT_THROW(Sgpdm::train(Y, Z.topRows(9), {10}, o, "x"), InputError);
  EXPECT_THROW(Sgpdm::train(Y, Z, {4, 4}, o, "x"), InputError);
  Y(2, 1) = std::nan("");
  EXPECT_THROW(Sgpdm::train(Y, Z, {10}, o, "x"), InputError);
}

TEST(Sgpdm, InitialisationPcaAndCca) {
  std::mt19937 rng(3);
  Matrix Ay = random_matrix(rng, 20, 3), Az = random_matrix(rng, 30, 3);
  Synthetic s = make_synthetic(2, 20, 4, Ay, Az);
  Matrix Yc = s.Y.rowwise() - s.Y.colwise().mean(), Zc = s.Z.rowwise() - s.Z.colwise().mean();
  for (LatentInit how : {LatentInit::pca, LatentInit::cca}) {
    Matrix X = initial_latent(Yc, Zc, 2, how);
    EXPECT_EQ(X.rows(), 40);
    EXPECT_TRUE(X.allFinite());
    EXPECT_GT(X.col(0).norm(), 1e-3);
  }
}

// A record of many latent points but no observation columns costs a few bytes per point, while
// rebuilding its predictors would cost O(N^3): it is refused before any kernel is formed.
TEST(Sgpdm, ARecordWithoutObservationColumnsIsRefused) {
  const int N = 6000;
  BinaryWriter p;
  p.put<std::int32_t>(1);
  p.put<std::uint8_t>(0);
  for (double v : {100.0, 1.0, 0.0, 1.0}) p.put<double>(v);
  p.put<std::int32_t>(0);
  p.put<std::uint64_t>(1);
  p.put<std::int32_t>(N);
  p.put_matrix(Eigen::MatrixXd(1, 0));
  p.put_matrix(Eigen::MatrixXd(1, 0));
  p.put_matrix(Eigen::MatrixXd(N, 0));
  p.put_matrix(Eigen::MatrixXd(N, 0));
  p.put_matrix(Eigen::MatrixXd::Zero(N, 1));
  p.put_matrix(Eigen::MatrixXd(0, 1));
  for (int o = 0; o < 2; ++o) {
    for (int k = 0; k < 3; ++k) p.put<double>(0.0);
    p.put_matrix(Eigen::MatrixXd(0, 1));
  }
  p.put<double>(0.0);                   // no back-constraint
  p.put_matrix(Eigen::MatrixXd(0, 1));
  p.put<std::uint8_t>(0);               // L-BFGS inference
  for (int k = 0; k < 4; ++k) p.put_matrix(Eigen::MatrixXd(0, 0));  // audio and visual predictors
  p.put<std::uint8_t>(0);                                           // no dynamics predictor
  expect_refused(p.bytes(), "no audio or no visual");
}

// The predictors are stored, not rebuilt: one that does not fit its model's data is refused,
// as is a dynamics predictor the options do not call for.
TEST(Sgpdm, StoredPredictorsMustFitTheirData) {
  auto [s, o] = small_problem(91, 2, 10, 5);
  const Sgpdm m = Sgpdm::train(s.Y, s.Z, s.lengths, o, "x");
  std::string bytes;
  m.write(bytes);
  std::string payload = bytes.substr(20, bytes.size() - 28);
  // The last field is the dynamics predictor's K^-1 T (18 x 2 doubles, after its u64 shape).
  const std::size_t weights = payload.size() - (16 + 18 * 2 * 8);
  std::uint64_t rows = 0;
  std::memcpy(&rows, payload.data() + weights, 8);
  ASSERT_EQ(rows, 18u);  // 20 frames in 2 runs: 18 transitions
  std::string shorter = payload.substr(0, weights);
  BinaryWriter w;
  w.put_matrix(Eigen::MatrixXd::Zero(17, 2));
  expect_refused(shorter + w.bytes(), "predictor of another size");
  std::string no_dynamics = payload.substr(0, weights - (16 + 18 * 18 * 8) - 1);
  expect_refused(no_dynamics + std::string(1, '\0'), "dynamics predictor that does not match");
}

// A sparse SGPDM (20 inducing points for 150 frames) learns the synthetic data's structure:
// held-out visual vectors are predicted from their audio; it saves and loads unchanged.
TEST(SparseSgpdm, PredictsHeldOutVisualFromAudioAndRoundTrips) {
  std::mt19937 rng(1234);
  Matrix Ay = random_matrix(rng, 20, 3, 1.2), Az = random_matrix(rng, 30, 3, 1.2);
  Synthetic train = make_synthetic(5, 30, 1, Ay, Az);
  Synthetic test = make_synthetic(3, 30, 2, Ay, Az);
  SgpdmOptions o;
  o.latent_dim = 2;
  o.inducing = 20;
  o.optimise.max_iterations = 150;
  TrainReport report;
  Sgpdm m = Sgpdm::train(train.Y, train.Z, train.lengths, o, "synthetic", &report);
  EXPECT_LT(report.final_objective, report.initial_objective);
  ASSERT_EQ(m.inducing().rows(), 20);
  EXPECT_TRUE(m.inducing().allFinite());
  std::string bytes;
  m.write(bytes);
  std::size_t pos = 0;
  Sgpdm back = Sgpdm::read(bytes, pos, "round trip");
  for (int q = 0; q < 3; ++q) {
    Matrix Yq = test.Y.middleRows(q * 30, 30), Zq = test.Z.middleRows(q * 30, 30);
    Matrix X0(30, 2);
    for (int t = 0; t < 30; ++t) X0.row(t) = m.nearest_latent(Yq.row(t).transpose()).transpose();
    Matrix X = m.optimise_sequence(Yq, X0);
    Matrix Zhat(30, 30);
    for (int t = 0; t < 30; ++t) {
      Zhat.row(t) = m.predict_visual(X.row(t).transpose()).transpose();
      EXPECT_EQ((back.predict_visual(X.row(t).transpose()) - Zhat.row(t).transpose()).norm(), 0.0);
    }
    EXPECT_GE(mean_correlation(Zhat, Zq), 0.85) << "sequence " << q;
  }
}

TEST(SparseSgpdm, LinearDynamicsAndNegativeCountsAreOptionErrors) {
  SgpdmOptions o;
  o.inducing = -1;
  EXPECT_THROW(o.validate(), InputError);
  o.inducing = 10;
  o.dynamics_linear = 0.5;
  EXPECT_THROW(o.validate(), InputError);
}

// A line search may try a kernel variance that underflows to 0 or overflows: the bound is then
// +infinity (the search backs off), never a loop looking for enough jitter.
TEST(SparseSgpdm, AnUnderflowingOrOverflowingKernelGivesAnInfiniteObjective) {
  std::mt19937 rng(45);
  const int N = 10, d = 2, M = 4;
  Problem pr = random_problem(rng, N, d);
  Matrix U = random_matrix(rng, M, d, 0.7);
  SparseSgpdmObjective obj(pr.Y, pr.Z, SequenceLayout({N}), d, M, DynamicsParams{});
  for (double log_alpha : {-1000.0, 1000.0}) {
    ObsParams py = pr.py;
    py.log_alpha = log_alpha;
    Vector g;
    EXPECT_EQ(obj(obj.pack(pr.X, U, py, pr.pz), g), std::numeric_limits<double>::infinity()) << log_alpha;
  }
}
