// The temporal convolutional network on small synthetic problems with known answers.
#include "nn/conv_network.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "core/error.hpp"
#include "nn/conv_crop.hpp"

using talkhead::BinaryReader;
using talkhead::BinaryWriter;
using talkhead::InputError;
using namespace talkhead::nn;

namespace {

struct Problem {
  std::vector<Eigen::MatrixXd> x, z, hx, hz;
};

// Utterances of several lengths whose target at frame t is a nonlinear function of the input
// `ahead` frames later: a network whose receptive field is narrower cannot learn it.
Problem lookahead_problem(int ahead) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0, 1);
  Problem p;
  for (int s = 0; s < 56; ++s) {
    const int T = 30 + 7 * (s % 5);  // steps mix lengths: crops and their masks are exercised
    Eigen::MatrixXd x(T, 2), z(T, 1);
    for (int t = 0; t < T; ++t) x.row(t) << n(rng), n(rng);
    for (int t = 0; t < T; ++t) {
      const int u = std::min(t + ahead, T - 1);
      z(t, 0) = std::abs(x(u, 0)) - 0.5 * x(u, 1);
    }
    (s < 48 ? p.x : p.hx).push_back(x);
    (s < 48 ? p.z : p.hz).push_back(z);
  }
  return p;
}

ConvNetworkOptions small(int depth) {
  ConvNetworkOptions o;
  o.channels = 16;
  o.depth = depth;
  o.dropout = 0;
  o.learning_rate = 3e-3;
  o.batch = 4;
  o.max_epochs = 100;
  o.patience = 100;
  return o;
}

// Over every held-out frame, as training measures it.
double heldout_error(const ConvNetwork& net, const Problem& p) {
  double err = 0, n = 0;
  for (std::size_t i = 0; i < p.hx.size(); ++i) {
    err += (net.predict(p.hx[i]) - p.hz[i]).squaredNorm();
    n += static_cast<double>(p.hz[i].size());
  }
  return err / n;
}

}  // namespace

TEST(ConvNetwork, LearnsWhatItsReceptiveFieldReachesAndNoFurther) {
  // Six frames ahead: one layer (radius 4) cannot see it, two (radius 8) can.
  ASSERT_EQ(receptive_radius(1), 4);
  ASSERT_EQ(receptive_radius(2), 8);
  const Problem p = lookahead_problem(6);
  double var = 0;
  for (const auto& z : p.hz) var += (z.array() - z.mean()).square().mean();
  var /= static_cast<double>(p.hz.size());
  WindowTrainReport report;
  const ConvNetwork two = ConvNetwork::train(p.x, p.z, p.hx, p.hz, small(2), &report);
  const double err = heldout_error(two, p);
  EXPECT_LT(err, 0.35 * var) << "held-out mse " << err << " against the target's variance " << var;
  EXPECT_NEAR(report.best_heldout_mse, err, 1e-4);
  EXPECT_EQ(two.input_dims(), 2);
  EXPECT_EQ(two.output_dims(), 1);
  const ConvNetwork one = ConvNetwork::train(p.x, p.z, p.hx, p.hz, small(1));
  const double blind = heldout_error(one, p);
  EXPECT_GT(blind, 0.8 * var) << "one layer: " << blind;
  EXPECT_GT(blind, 3 * err);
}

TEST(ConvNetwork, AFrameDependsOnItsReceptiveFieldAloneAndTheNetworkRoundTrips) {
  const Problem p = lookahead_problem(2);
  ConvNetworkOptions o = small(3);
  o.dropout = 0.2;
  o.max_epochs = 5;
  const ConvNetwork net = ConvNetwork::train(p.x, p.z, p.hx, p.hz, o);
  BinaryWriter w;
  net.write(w);
  BinaryReader r(w.bytes(), 0, w.bytes().size(), "net.bin", "network");
  const ConvNetwork back = ConvNetwork::read(r);
  EXPECT_TRUE(r.at_end());
  EXPECT_EQ(back.settings(), net.settings());
  for (const auto& x : p.hx) EXPECT_EQ(back.predict(x), net.predict(x));
  EXPECT_EQ(net.predict(p.hx[0].topRows(1)).rows(), 1);
  // A line predicted in pieces with R frames of margin gives the frames of the whole line
  // (what Method::context_frames promises its callers).
  const int R = receptive_radius(o.depth);
  Eigen::MatrixXd line(300, 2);
  for (Eigen::Index t = 0; t < line.rows(); ++t) line.row(t) = p.hx[t % p.hx.size()].row(t % 30);
  const Eigen::MatrixXd whole = net.predict(line);
  const Eigen::MatrixXd piece = net.predict(line.middleRows(100 - R, 100 + 2 * R));
  EXPECT_LT((piece.middleRows(R, 100) - whole.middleRows(100, 100)).cwiseAbs().maxCoeff(), 1e-5);
}

// A step of a 10- and a 30-frame utterance: both become 10 frames; the long one's crop keeps its
// own columns, and the frames within the radius of a cut, and only those, lose their target.
TEST(ConvNetwork, AStepCropsToItsShortestUtteranceAndMasksTheCuts) {
  using detail::Sample;
  auto numbered = [](long rows, long cols, float base) {
    Sample m(rows, cols);
    for (long r = 0; r < rows; ++r)
      for (long c = 0; c < cols; ++c) m(r, c) = base + 100 * r + c;
    return m;
  };
  const std::vector<Sample> X = {numbered(2, 10, 0), numbered(2, 30, 1000)};
  const std::vector<Sample> Y = {numbered(3, 10, 5000), numbered(3, 30, 9000)};
  const int radius = 3;
  std::mt19937_64 rng(1);
  std::vector<Sample> bx, by;
  bool saw_start = false, saw_middle = false, saw_end = false;
  for (int step = 0; step < 200; ++step) {
    detail::crop_batch(X, Y, {0, 1}, radius, rng, bx, by);
    ASSERT_EQ(bx.size(), 2u);
    for (const auto& m : bx) ASSERT_EQ(m.nc(), 10);
    EXPECT_TRUE(dlib::equal(bx[0], X[0]));
    EXPECT_TRUE(dlib::equal(by[0], Y[0])) << "the short utterance is whole: every target kept";
    const long first = static_cast<long>(bx[1](0, 0)) - 1000;
    ASSERT_GE(first, 0);
    ASSERT_LE(first, 20);
    saw_start |= first == 0;
    saw_end |= first == 20;
    saw_middle |= first > 0 && first < 20;
    for (long c = 0; c < 10; ++c) {
      EXPECT_EQ(bx[1](1, c), X[1](1, first + c));
      const bool cut = (first > 0 && c < radius) || (first + 10 < 30 && c >= 10 - radius);
      for (long k = 0; k < 3; ++k)
        if (cut)
          EXPECT_TRUE(std::isnan(by[1](k, c))) << "first " << first << " column " << c;
        else
          EXPECT_EQ(by[1](k, c), Y[1](k, first + c)) << "first " << first << " column " << c;
    }
  }
  EXPECT_TRUE(saw_start && saw_middle && saw_end);
}

TEST(ConvNetwork, SameSeedSameNetworkOtherSeedAnother) {
  const Problem p = lookahead_problem(2);
  ConvNetworkOptions o = small(2);
  o.dropout = 0.3;  // dropout masks must follow the seed too
  o.max_epochs = 4;
  auto bytes = [&](const ConvNetworkOptions& opts) {
    BinaryWriter w;
    ConvNetwork::train(p.x, p.z, p.hx, p.hz, opts).write(w);
    return w.bytes();
  };
  const std::string a = bytes(o);
  EXPECT_EQ(bytes(o), a);
  o.seed = 2;
  EXPECT_NE(bytes(o), a);
}

TEST(ConvNetwork, RejectsBadInputsOptionsAndRecords) {
  const Problem p = lookahead_problem(2);
  ConvNetworkOptions o = small(2);
  o.max_epochs = 1;
  const ConvNetwork net = ConvNetwork::train(p.x, p.z, p.hx, p.hz, o);
  EXPECT_THROW(net.predict(Eigen::MatrixXd::Zero(5, 3)), InputError);
  EXPECT_THROW(net.predict(Eigen::MatrixXd::Zero(0, 2)), InputError);
  EXPECT_THROW(ConvNetwork::train({}, {}, p.hx, p.hz, o), InputError);
  EXPECT_THROW(ConvNetwork::train(p.x, p.z, {}, {}, o), InputError);
  for (auto bad : {&ConvNetworkOptions::depth, &ConvNetworkOptions::channels, &ConvNetworkOptions::batch}) {
    ConvNetworkOptions b = o;
    b.*bad = 0;
    EXPECT_THROW(b.validate(), InputError);
  }
  ConvNetworkOptions deep = o;
  deep.depth = 7;
  EXPECT_THROW(deep.validate(), InputError);
  // Held-out targets that make every epoch's error NaN: no network to keep, an error not a
  // half-made network.
  std::vector<Eigen::MatrixXd> nan_z = p.hz;
  nan_z[0](0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ConvNetwork::train(p.x, p.z, p.hx, nan_z, o), InputError);

  BinaryWriter w;
  net.write(w);
  const std::string good = w.bytes();
  for (std::size_t cut : {std::size_t{3}, good.size() / 2, good.size() - 1}) {
    const std::string part = good.substr(0, cut);
    BinaryReader r(part, 0, part.size(), "net.bin", "network");
    try {
      ConvNetwork::read(r);
      ADD_FAILURE() << "a record cut to " << cut << " bytes was read";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "net.bin");
    }
  }
  std::string other = good;  // a kernel width this build does not have
  const std::int32_t kernel = 7;
  std::memcpy(other.data() + 12, &kernel, sizeof kernel);
  BinaryReader r(other, 0, other.size(), "net.bin", "network");
  EXPECT_THROW(ConvNetwork::read(r), InputError);
}

extern "C" void openblas_set_num_threads(int);
extern "C" int openblas_get_num_threads(void);

TEST(ConvNetwork, SameNetworkForOneOrTwoBlasThreads) {
  const Problem p = lookahead_problem(2);
  ConvNetworkOptions o = small(2);
  o.channels = 128;  // products large enough for OpenBLAS to split them
  o.max_epochs = 2;
  const int threads = openblas_get_num_threads();
  std::vector<std::string> bytes;
  for (int n : {1, 2}) {
    openblas_set_num_threads(n);
    BinaryWriter w;
    ConvNetwork::train(p.x, p.z, p.hx, p.hz, o).write(w);
    bytes.push_back(w.bytes());
  }
  openblas_set_num_threads(threads);
  EXPECT_TRUE(bytes[0] == bytes[1]);
}
