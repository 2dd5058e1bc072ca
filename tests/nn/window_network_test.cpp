// The sliding-window network on small synthetic problems with known answers.
#include "nn/window_network.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "core/error.hpp"

using talkhead::BinaryReader;
using talkhead::BinaryWriter;
using talkhead::InputError;
using namespace talkhead::nn;

namespace {

// Sentences whose target is a nonlinear function of the *next* frame's input: only a window
// that reaches one frame ahead can learn it.
struct Problem {
  std::vector<Eigen::MatrixXd> x, z, hx, hz;
};

Problem lookahead_problem() {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0, 1);
  Problem p;
  for (int s = 0; s < 14; ++s) {
    Eigen::MatrixXd x(40, 2), z(40, 1);
    for (int t = 0; t < 40; ++t) x.row(t) << n(rng), n(rng);
    for (int t = 0; t < 40; ++t) {
      const int u = std::min(t + 1, 39);
      z(t, 0) = std::abs(x(u, 0)) - 0.5 * x(u, 1);
    }
    (s < 10 ? p.x : p.hx).push_back(x);
    (s < 10 ? p.z : p.hz).push_back(z);
  }
  return p;
}

WindowNetworkOptions small() {
  WindowNetworkOptions o;
  o.input_context = 1;
  o.output_context = 0;
  o.hidden = 32;
  o.depth = 2;
  o.dropout = 0;
  o.learning_rate = 3e-3;
  o.batch = 32;
  o.max_epochs = 150;
  o.patience = 150;
  return o;
}

double mse(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).squaredNorm() / a.size(); }

}  // namespace

TEST(WindowNetwork, LearnsAFunctionOfTheNextFrame) {
  const Problem p = lookahead_problem();
  WindowTrainReport report;
  WindowNetwork net = WindowNetwork::train(p.x, p.z, p.hx, p.hz, small(), &report);
  double err = 0, var = 0;
  for (std::size_t i = 0; i < p.hx.size(); ++i) {
    err += mse(net.predict(p.hx[i]), p.hz[i]);
    var += (p.hz[i].array() - p.hz[i].mean()).square().mean();
  }
  // The target's variance is about 0.61; a mean predictor scores that, the network a tenth.
  EXPECT_LT(err, 0.1 * var) << "held-out mse " << err / p.hx.size();
  EXPECT_NEAR(report.best_heldout_mse, err / p.hx.size(), 1e-4);
  EXPECT_GE(report.epochs, report.best_epoch);
  EXPECT_EQ(net.input_dims(), 2);
  EXPECT_EQ(net.output_dims(), 1);

  // Without the look-ahead (K = 0) it cannot: the same network stays far worse.
  WindowNetworkOptions blind = small();
  blind.input_context = 0;
  WindowNetwork b = WindowNetwork::train(p.x, p.z, p.hx, p.hz, blind);
  double blind_err = 0;
  for (std::size_t i = 0; i < p.hx.size(); ++i) blind_err += mse(b.predict(p.hx[i]), p.hz[i]);
  EXPECT_GT(blind_err, 5 * err);
}

TEST(WindowNetwork, AveragesOverlappingOutputWindowsAndRoundTrips) {
  const Problem p = lookahead_problem();
  WindowNetworkOptions o = small();
  o.output_context = 2;
  o.dropout = 0.2;
  o.max_epochs = 10;
  WindowNetwork net = WindowNetwork::train(p.x, p.z, p.hx, p.hz, o);
  BinaryWriter w;
  net.write(w);
  BinaryReader r(w.bytes(), 0, w.bytes().size(), "net.bin", "network");
  WindowNetwork back = WindowNetwork::read(r);
  EXPECT_TRUE(r.at_end());
  EXPECT_EQ(back.settings(), net.settings());
  for (const auto& x : p.hx) EXPECT_EQ(back.predict(x), net.predict(x));
  // A one-frame sentence still gets one prediction (windows clamp at the ends).
  EXPECT_EQ(net.predict(p.hx[0].topRows(1)).rows(), 1);
  // A long line is predicted a chunk of frames at a time (bounded memory): moved by
  // one batch (256 frames) against the chunks, its frames away from the ends are predicted
  // the same, those that straddle a chunk's edge included.
  Eigen::MatrixXd line(5000, p.hx[0].cols());
  for (Eigen::Index t = 0; t < line.rows(); ++t) line.row(t) = p.hx[0].row(t % p.hx[0].rows()) * (1.0 + 1e-4 * (t % 7));
  const Eigen::MatrixXd whole = net.predict(line), moved = net.predict(line.bottomRows(line.rows() - 256));
  const int margin = 2 * (o.input_context + o.output_context) + 2;
  for (Eigen::Index t = 256 + margin; t < line.rows() - margin; ++t)
    ASSERT_EQ(whole.row(t), moved.row(t - 256)) << "frame " << t;
}

TEST(WindowNetwork, SameSeedSameNetworkOtherSeedAnother) {
  const Problem p = lookahead_problem();
  WindowNetworkOptions o = small();
  o.dropout = 0.3;  // dropout masks must follow the seed too
  o.max_epochs = 8;
  auto bytes = [&](const WindowNetworkOptions& opts) {
    BinaryWriter w;
    WindowNetwork::train(p.x, p.z, p.hx, p.hz, opts).write(w);
    return w.bytes();
  };
  const std::string a = bytes(o);
  EXPECT_EQ(bytes(o), a);
  o.seed = 2;
  EXPECT_NE(bytes(o), a);
}

TEST(WindowNetwork, RejectsBadInputsOptionsAndRecords) {
  const Problem p = lookahead_problem();
  WindowNetworkOptions o = small();
  o.max_epochs = 1;
  WindowNetwork net = WindowNetwork::train(p.x, p.z, p.hx, p.hz, o);
  EXPECT_THROW(net.predict(Eigen::MatrixXd::Zero(5, 3)), InputError);  // wrong width
  EXPECT_THROW(net.predict(Eigen::MatrixXd::Zero(0, 2)), InputError);  // no frames
  EXPECT_THROW(WindowNetwork::train({}, {}, p.hx, p.hz, o), InputError);
  EXPECT_THROW(WindowNetwork::train(p.x, p.z, {}, {}, o), InputError);
  std::vector<Eigen::MatrixXd> short_z = p.z;
  short_z[0].conservativeResize(3, Eigen::NoChange);  // (assigning its own block would alias)
  EXPECT_THROW(WindowNetwork::train(p.x, short_z, p.hx, p.hz, o), InputError);
  for (auto bad : {&WindowNetworkOptions::depth, &WindowNetworkOptions::hidden, &WindowNetworkOptions::batch}) {
    WindowNetworkOptions b = o;
    b.*bad = 0;
    EXPECT_THROW(b.validate(), InputError);
  }
  WindowNetworkOptions b = o;
  b.dropout = 1;
  EXPECT_THROW(b.validate(), InputError);
  std::vector<Eigen::MatrixXd> nan_z = p.hz;  // every epoch's held-out error NaN
  nan_z[0](0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(WindowNetwork::train(p.x, p.z, p.hx, nan_z, o), InputError);

  BinaryWriter w;
  net.write(w);
  const std::string good = w.bytes();
  for (std::size_t cut : {std::size_t{3}, good.size() / 2, good.size() - 1}) {
    const std::string part = good.substr(0, cut);
    BinaryReader r(part, 0, part.size(), "net.bin", "network");
    try {
      WindowNetwork::read(r);
      ADD_FAILURE() << "a record cut to " << cut << " bytes was read";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "net.bin");
    }
  }
  // A depth the architecture does not allow, in an otherwise whole record.
  std::string deep = good;
  const std::int32_t depth = 9;
  std::memcpy(deep.data() + 12, &depth, sizeof depth);
  BinaryReader r(deep, 0, deep.size(), "net.bin", "network");
  EXPECT_THROW(WindowNetwork::read(r), InputError);
}

extern "C" void openblas_set_num_threads(int);
extern "C" int openblas_get_num_threads(void);

// dlib's products run in OpenBLAS: its thread count must not change the network.
TEST(WindowNetwork, SameNetworkForOneOrTwoBlasThreads) {
  const Problem p = lookahead_problem();
  WindowNetworkOptions o = small();
  o.hidden = 256;  // products large enough for OpenBLAS to split them
  o.batch = 128;
  o.max_epochs = 3;
  const int threads = openblas_get_num_threads();
  std::vector<std::string> bytes;
  for (int n : {1, 2}) {
    openblas_set_num_threads(n);
    BinaryWriter w;
    WindowNetwork::train(p.x, p.z, p.hx, p.hz, o).write(w);
    bytes.push_back(w.bytes());
  }
  openblas_set_num_threads(threads);
  EXPECT_TRUE(bytes[0] == bytes[1]);
}

TEST(WindowNetwork, TheCosineScheduleFallsFromTheRateTowardsZero) {
  WindowNetworkOptions o;
  o.learning_rate = 2e-3;
  o.max_epochs = 20;
  EXPECT_DOUBLE_EQ(o.learning_rate_at(1), 2e-3);
  EXPECT_DOUBLE_EQ(o.learning_rate_at(20), 2e-3);  // constant: every epoch alike
  o.schedule = LearningRateSchedule::cosine;
  EXPECT_DOUBLE_EQ(o.learning_rate_at(1), 2e-3);
  EXPECT_NEAR(o.learning_rate_at(11), 1e-3, 1e-12);  // halfway
  for (int e = 2; e <= 20; ++e) EXPECT_LT(o.learning_rate_at(e), o.learning_rate_at(e - 1)) << e;
  EXPECT_GT(o.learning_rate_at(20), 0);
  EXPECT_LT(o.learning_rate_at(20), 2e-3 * 0.01);
  EXPECT_EQ(parse_schedule(schedule_name(LearningRateSchedule::cosine)), LearningRateSchedule::cosine);
  EXPECT_EQ(parse_schedule("constant"), LearningRateSchedule::constant);
  EXPECT_THROW(parse_schedule("linear"), InputError);
}
