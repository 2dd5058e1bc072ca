#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <set>

#include "core/error.hpp"

#include "methods/registry.hpp"
#include "methods/regression.hpp"
#include "methods/stream_network.hpp"

using namespace talkhead;

namespace {

// The three networks small, in batches of 16, the stream looking 1 frame ahead.
MethodOptions small_networks(int hidden, int depth, int input_context, int epochs) {
  MethodOptions o;
  for (auto* n : {&o.phone_network, &o.audio_network, &o.stream_network}) {
    n->hidden = hidden;
    n->depth = depth;
    n->input_context = input_context;
    n->batch = 16;
    n->max_epochs = epochs;
  }
  o.stream_lookahead = 1;
  return o;
}

}  // namespace

TEST(Ridge, MatchesTheClosedFormWithAnUnpenalisedIntercept) {
  // Small hand case: z = 2 + 3 x exactly; lambda = 0 recovers it, lambda > 0 shrinks only the
  // slope: slope = Sxz / (Sxx + lambda) with centred sums, intercept = mean(z) - slope mean(x).
  Eigen::MatrixXd X(4, 1), Z(4, 1);
  X << 0, 1, 2, 3;
  Z << 2, 5, 8, 11;
  Eigen::MatrixXd W = ridge(X, Z, 0.0);
  EXPECT_NEAR(W(0, 0), 2.0, 1e-12);
  EXPECT_NEAR(W(1, 0), 3.0, 1e-12);
  const double sxx = 5.0, sxz = 15.0;  // centred: x = -1.5..1.5, z = -4.5..4.5
  Eigen::MatrixXd W2 = ridge(X, Z, 1.0);
  EXPECT_NEAR(W2(1, 0), sxz / (sxx + 1.0), 1e-12);
  EXPECT_NEAR(W2(0, 0), 6.5 - W2(1, 0) * 1.5, 1e-12);
  // Against the normal equations on a random multi-output case.
  std::srand(7);
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(30, 3), B = Eigen::MatrixXd::Random(30, 2);
  Eigen::MatrixXd Wr = ridge(A, B, 0.5);
  Eigen::MatrixXd Ac = A.rowwise() - A.colwise().mean(), Bc = B.rowwise() - B.colwise().mean();
  Eigen::MatrixXd expect = (Ac.transpose() * Ac + 0.5 * Eigen::MatrixXd::Identity(3, 3)).inverse() * Ac.transpose() * Bc;
  EXPECT_NEAR((Wr.bottomRows(3) - expect).norm(), 0, 1e-10);
}

TEST(Methods, TrainPredictAndPersist) {
  // Visual = a lagged copy of audio plus a phone-dependent offset: both regressions must fit
  // well, and the mean face is the mean.
  MethodTrainingData train, val;
  std::srand(11);
  for (int s = 0; s < 6; ++s) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Random(50, 2);
    std::vector<std::string> ph(50);
    Eigen::MatrixXd v(50, 1);
    for (int t = 0; t < 50; ++t) {
      ph[t] = (t / 5) % 2 ? "AA" : "M";
      v(t, 0) = a(std::max(0, t - 1), 0) + (ph[t] == "AA" ? 1.0 : 0.0);
    }
    (s < 4 ? train : val).audio.push_back(a);
    (s < 4 ? train : val).visual.push_back(v);
    (s < 4 ? train : val).phones.push_back(ph);
  }
  MethodOptions options = small_networks(32, 2, 2, 60);
  for (auto* n : {&options.phone_network, &options.audio_network, &options.stream_network}) n->dropout = 0.1;
  options.network_coefficients = 0;  // the two columns: all of them
  options.phones_network_on = false;  // its own test: ThePhonesNetworkIsTrainedByDefaultAndHearsNoSound
  options.sparse_sgpdm_on = true;
  options.sparse_sgpdm.inducing = 40;
  options.sparse_sgpdm.latent_dim = 3;
  options.sparse_sgpdm.label_context = 2;
  options.sparse_sgpdm.label_step = 1;
  options.sparse_sgpdm.audio_context = 1;
  auto models = train_methods(train, val, options);
  ASSERT_EQ(models.size(), 8u);
  EXPECT_EQ(models[0]->name(), "mean-face");
  EXPECT_EQ(models[1]->name(), "window-regression");
  EXPECT_EQ(models[2]->name(), "phone-regression");
  EXPECT_EQ(models[3]->name(), "voice-puppetry");
  EXPECT_TRUE(models[3]->predict(val.audio[0], val.phones[0], {}).allFinite());
  auto mf = models[0]->predict(val.audio[0], val.phones[0], {});
  EXPECT_NEAR(mf(0, 0), mf(49, 0), 1e-15);
  auto wr = models[1]->predict(val.audio[0], val.phones[0], {});
  auto pr = models[2]->predict(val.audio[0], val.phones[0], {});
  EXPECT_LT((wr - val.visual[0]).squaredNorm() / 50, 0.35);  // the lagged audio part (phones: 0.25 var)
  EXPECT_LT((pr - val.visual[0]).squaredNorm() / 50, 0.40);  // the phone part
  // The networks: from phones, from audio; both well below the variance (about 0.55).
  EXPECT_EQ(models[4]->name(), "dnn-window");
  EXPECT_EQ(models[5]->name(), "dnn-window-audio");
  EXPECT_EQ(models[6]->name(), "dnn-stream");
  for (int m : {4, 5, 6}) {
    EXPECT_TRUE(models[m]->fits(2, 1));
    EXPECT_FALSE(models[m]->fits(2, 2));
    EXPECT_LT((models[m]->predict(val.audio[0], val.phones[0], {}) - val.visual[0]).squaredNorm() / 50, 0.45)
        << models[m]->name();
  }
  EXPECT_FALSE(models[5]->fits(3, 1));  // the audio network's input width
  // sgpdm-sparse: one sparse SGPDM over all 200 training frames, from the audio and visemes.
  EXPECT_EQ(models[7]->name(), "sgpdm-sparse");
  EXPECT_TRUE(models[7]->fits(2, 1));
  EXPECT_FALSE(models[7]->fits(3, 1));
  EXPECT_LT((models[7]->predict(val.audio[0], val.phones[0], {}) - val.visual[0]).squaredNorm() / 50, 0.45);
  // dnn-stream: a frame from the rows it sees (edges replicated) is that frame of the sentence.
  const auto& stream = dynamic_cast<const StreamNetwork&>(*models[6]);
  EXPECT_EQ(stream.lookahead(), 1);
  EXPECT_EQ(stream.past(), 3);
  const Eigen::MatrixXd whole = stream.predict(val.audio[0], val.phones[0], {});
  for (int u : {0, 1, 20, 48, 49}) {
    Eigen::MatrixXd window(stream.past() + stream.lookahead() + 1, val.audio[0].cols());
    for (Eigen::Index j = 0; j < window.rows(); ++j)
      window.row(j) = val.audio[0].row(std::clamp<Eigen::Index>(u - stream.past() + j, 0, 49));
    EXPECT_NEAR((stream.predict_window(window) - whole.row(u)).cwiseAbs().maxCoeff(), 0.0, 1e-5) << "frame " << u;
  }
  BinaryWriter w;
  for (const auto& m : models) m->write(w);
  const std::string bytes = w.bytes();
  BinaryReader r(bytes, 0, bytes.size(), "mem", "methods");
  for (const auto& m : models) {
    auto back = read_method(r);
    EXPECT_EQ(back->name(), m->name());
    EXPECT_EQ(back->predict(val.audio[1], val.phones[1], {}), m->predict(val.audio[1], val.phones[1], {}));
  }
}

TEST(Methods, NetworksReadOnlyTheirLeadingCoefficients) {
  // The face follows the audio's first column; networks reading 2 of its 3 columns predict the
  // same whatever the third holds, before and after their records are written and read.
  std::srand(3);
  MethodTrainingData train, val;
  for (int s = 0; s < 5; ++s) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Random(40, 3);
    (s < 4 ? train : val).audio.push_back(a);
    (s < 4 ? train : val).visual.push_back(a.col(0));
    (s < 4 ? train : val).phones.push_back(std::vector<std::string>(40, s % 2 ? "AA" : "M"));
  }
  MethodOptions options = small_networks(16, 1, 1, 5);
  options.network_coefficients = 2;
  options.only = {"dnn-window", "dnn-window-audio", "dnn-stream"};
  const auto models = train_methods(train, val, options);
  ASSERT_EQ(models.size(), 3u);
  Eigen::MatrixXd altered = val.audio[0];
  altered.col(2).setRandom();
  BinaryWriter w;
  for (const auto& m : models) m->write(w);
  const std::string bytes = w.bytes();
  BinaryReader r(bytes, 0, bytes.size(), "mem", "methods");
  for (const auto& m : models) {
    const MethodPtr back = read_method(r);
    const Eigen::MatrixXd p = m->predict(val.audio[0], val.phones[0], {});
    EXPECT_EQ(m->predict(altered, val.phones[0], {}), p) << m->name();
    EXPECT_EQ(back->predict(altered, val.phones[0], {}), p) << m->name();
    EXPECT_NE(m->settings().find("mfcc=2"), std::string::npos) << m->settings();
    EXPECT_EQ(back->settings(), m->settings());
    EXPECT_TRUE(back->fits(3, 1)) << m->name();
    EXPECT_TRUE(back->fits(2, 1)) << m->name();  // the model's MFCC may have just the 2 it reads
    EXPECT_FALSE(back->fits(1, 1)) << m->name();
  }
  // The live path reads the same coefficients: a frame from the rows it sees is that frame.
  const auto& stream = dynamic_cast<const StreamNetwork&>(*models[2]);
  const Eigen::MatrixXd whole = stream.predict(altered, val.phones[0], {});
  for (int u : {0, 17, 39}) {
    Eigen::MatrixXd window(stream.past() + stream.lookahead() + 1, 3);
    for (Eigen::Index j = 0; j < window.rows(); ++j)
      window.row(j) = val.audio[0].row(std::clamp<Eigen::Index>(u - stream.past() + j, 0, 39));
    EXPECT_NEAR((stream.predict_window(window) - whole.row(u)).cwiseAbs().maxCoeff(), 0.0, 1e-5) << "frame " << u;
  }
  altered.col(1).setRandom();  // a column it reads
  EXPECT_NE(models[1]->predict(altered, val.phones[0], {}), models[1]->predict(val.audio[0], val.phones[0], {}));
  // More coefficients than the audio has: an options error, not a crash.
  options.network_coefficients = 4;
  for (const char* name : {"dnn-window-audio", "dnn-stream"}) {
    try {
      train_method(*find_method_type(name), train, val, options);
      ADD_FAILURE() << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("MFCC coefficients"), std::string::npos) << e.what();
    }
  }
  // Records with a bad coefficient count or input kind are refused as such.
  auto refused = [](const std::string& record, const std::string& why) {
    BinaryReader r(record, 0, record.size(), "mem", "methods");
    try {
      read_method(r);
      ADD_FAILURE() << why;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  BinaryWriter stream_record;
  stream_record.put_string("dnn-stream");
  for (std::int32_t v : {-1, 0, 1}) stream_record.put<std::int32_t>(v);  // tag, count 0, look-ahead
  refused(stream_record.bytes(), "bad MFCC coefficient count");
  for (std::uint8_t kind : {2, 3}) {
    BinaryWriter window_record;
    window_record.put_string("dnn-window-audio");
    window_record.put<std::uint64_t>(0);  // an empty alphabet
    window_record.put<std::uint8_t>(kind);
    window_record.put<std::int32_t>(0);
    refused(window_record.bytes(), kind == 2 ? "bad MFCC coefficient count" : "bad network input kind");
  }
}

TEST(Methods, ThePhonesNetworkIsTrainedByDefaultAndHearsNoSound) {
  // The face follows the phones; dnn-window-phones predicts the same from any sound.
  std::srand(4);
  MethodTrainingData train, val;
  for (int s = 0; s < 5; ++s) {
    std::vector<std::string> ph(40);
    Eigen::MatrixXd v(40, 1);
    for (int t = 0; t < 40; ++t) {
      ph[t] = (t / 4 + s) % 2 ? "AA" : "M";
      v(t, 0) = ph[t] == "AA" ? 1.0 : 0.0;
    }
    (s < 4 ? train : val).audio.push_back(Eigen::MatrixXd::Random(40, 3));
    (s < 4 ? train : val).visual.push_back(v);
    (s < 4 ? train : val).phones.push_back(ph);
  }
  MethodOptions options = small_networks(32, 1, 1, 60);
  options.phone_network.dropout = 0;  // the face is a function of the phones: fit it
  options.network_coefficients = 2;
  options.stream_network_on = false;
  auto names = [](const std::vector<MethodPtr>& ms) {
    std::set<std::string> out;
    for (const auto& m : ms) out.insert(m->name());
    return out;
  };
  EXPECT_TRUE(MethodOptions{}.phones_network_on);  // on by default
  options.phones_network_on = false;
  EXPECT_FALSE(names(train_methods(train, val, options)).count("dnn-window-phones"));
  options.phones_network_on = true;
  const auto models = train_methods(train, val, options);
  const auto it = std::find_if(models.begin(), models.end(), [](const MethodPtr& m) { return m->name() == "dnn-window-phones"; });
  ASSERT_NE(it, models.end());
  const MethodPtr& net = *it;
  const Eigen::MatrixXd p = net->predict(val.audio[0], val.phones[0], {});
  EXPECT_EQ(net->predict(Eigen::MatrixXd::Random(40, 3), val.phones[0], {}), p);
  EXPECT_LT((p - val.visual[0]).squaredNorm() / 40, 0.05);  // the variance is 0.25
  EXPECT_TRUE(net->fits(3, 1));
  EXPECT_TRUE(net->fits(20, 1));  // it reads no audio: any MFCC width
  EXPECT_EQ(net->settings().find("mfcc"), std::string::npos);
  BinaryWriter w;
  net->write(w);
  const std::string bytes = w.bytes();
  BinaryReader r(bytes, 0, bytes.size(), "mem", "methods");
  const MethodPtr back = read_method(r);
  EXPECT_EQ(back->name(), "dnn-window-phones");
  EXPECT_EQ(back->predict(val.audio[0], val.phones[0], {}), p);
}

TEST(Methods, OtherVoicesFollowTheirSentencesAndStayOutWithThem) {
  MethodTrainingData d;
  for (int s = 0; s < 3; ++s) {
    d.audio.push_back(Eigen::MatrixXd::Constant(4, 2, s));
    d.visual.push_back(Eigen::MatrixXd::Constant(4, 1, 10 + s));
    d.phones.push_back(std::vector<std::string>(4, "AA"));
  }
  EXPECT_EQ(with_other_voices(d, 0, 3).audio.size(), 3u);  // no copies: the sentences
  for (int s = 0; s < 3; ++s) d.other_voices.push_back(Eigen::MatrixXd::Constant(4, 2, 100 + s));
  const MethodTrainingData learn = with_other_voices(d, 0, 2);  // sentence 2 held out
  ASSERT_EQ(learn.audio.size(), 4u);
  EXPECT_EQ(learn.audio[2](0, 0), 100);
  EXPECT_EQ(learn.audio[3](0, 0), 101);
  EXPECT_EQ(learn.visual[3](0, 0), 11);
  EXPECT_EQ(learn.phones.size(), 4u);
  EXPECT_TRUE(learn.other_voices.empty());
}

TEST(Methods, NetworksLearnFromTheOtherVoices) {
  // The face follows the audio's first column; the other voice shifts that column by 3 (far
  // outside the speaker's range). A network that learnt from that voice's copies predicts it
  // better than one that did not.
  std::srand(5);
  MethodTrainingData train, other_voice;
  for (int s = 0; s < 8; ++s) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Random(60, 2);
    Eigen::MatrixXd v = a.col(0);
    MethodTrainingData& to = s < 6 ? train : other_voice;
    Eigen::MatrixXd other = a;
    other.col(0).array() += 3;
    to.audio.push_back(s < 6 ? a : other);
    to.visual.push_back(v);
    to.phones.push_back(std::vector<std::string>(60, "AA"));
    if (s < 6) to.other_voices.push_back(other);
  }
  MethodTrainingData plain = train;
  plain.other_voices.clear();
  MethodOptions options;
  options.audio_network.hidden = 32;
  options.audio_network.depth = 2;
  options.audio_network.dropout = 0;
  options.audio_network.input_context = 1;
  options.audio_network.output_context = 0;
  options.audio_network.batch = 16;
  options.audio_network.max_epochs = 40;
  options.only = {"dnn-window-audio"};
  options.network_coefficients = 0;
  const MethodType& row = *find_method_type("dnn-window-audio");
  auto error = [&](const MethodTrainingData& t) {
    const MethodPtr m = train_method(row, t, other_voice, options);
    double e = 0;
    for (std::size_t i = 0; i < other_voice.audio.size(); ++i)
      e += (m->predict(other_voice.audio[i], other_voice.phones[i], {}) - other_voice.visual[i]).squaredNorm();
    return e;
  };
  const double with = error(train), without = error(plain);
  EXPECT_LT(with, 0.5 * without) << with << " vs " << without;
}

// The registry: one row per name, aliases resolve to a row, the SSGPDM's rows are the state
// models', every other row can be trained and read.
TEST(MethodRegistry, NamesAreUniqueAliasesResolveAndTrainedRowsAreComplete) {
  std::set<std::string> names;
  for (const auto& t : method_types()) {
    EXPECT_TRUE(names.insert(t.name).second) << t.name;
    EXPECT_EQ(find_method_type(t.name), &t);
    EXPECT_FALSE(t.summary.empty()) << t.name;
    if (t.state_models) {
      EXPECT_FALSE(t.train || t.read || t.wanted) << t.name;
    } else {
      EXPECT_TRUE(t.train && t.read && t.wanted) << t.name;
    }
  }
  EXPECT_TRUE(names.count("sgpdm-sparse"));
  EXPECT_TRUE(names.count("dnn-window"));
  EXPECT_TRUE(names.count("dnn-window-phones"));
  EXPECT_FALSE(find_method_type("dnn-window-phones")->reads_audio);
  ASSERT_NE(find_method_type("optimise"), nullptr);
  EXPECT_EQ(find_method_type("optimise")->name, "ssgpdm-vlmm-optimise");
  EXPECT_EQ(find_method_type("predict")->name, "ssgpdm-vlmm-predict");
  EXPECT_EQ(find_method_type("dnn-windw"), nullptr);
  EXPECT_NE(method_type_list().find("sgpdm-sparse"), std::string::npos);
}

TEST(MethodRegistry, ARecordOfAnUnknownMethodIsAnInputError) {
  BinaryWriter w;
  w.put_string("dnn-windw");
  const std::string bytes = w.bytes();
  BinaryReader r(bytes, 0, bytes.size(), "mem.thm", "methods");
  try {
    read_method(r);
    FAIL() << "read an unknown method";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dnn-windw"), std::string::npos) << e.what();
  }
  // The SSGPDM's rows have no record of their own either.
  BinaryWriter s;
  s.put_string("ssgpdm-vlmm-optimise");
  const std::string sb = s.bytes();
  BinaryReader rs(sb, 0, sb.size(), "mem.thm", "methods");
  EXPECT_THROW(read_method(rs), InputError);
}

// The rule every client applies: the window networks share phone_network's settings, each
// keeps its input window; the stream network keeps its window and size, takes the schedule.
TEST(MethodRegistry, NetworkOptionsAreSharedByTheDocumentedRule) {
  MethodOptions o;
  o.phone_network.hidden = 48;
  o.phone_network.depth = 3;
  o.phone_network.max_epochs = 7;
  o.phone_network.learning_rate = 0.003;
  o.phone_network.input_context = 10;
  o.audio_network.input_context = 5;
  o.stream_network.hidden = 64;
  o.share_network_options(9);
  EXPECT_EQ(o.audio_network.hidden, 48);
  EXPECT_EQ(o.audio_network.depth, 3);
  EXPECT_EQ(o.audio_network.max_epochs, 7);
  EXPECT_EQ(o.audio_network.input_context, 5);
  EXPECT_EQ(o.phone_network.input_context, 10);
  EXPECT_EQ(o.stream_network.hidden, 64);
  EXPECT_EQ(o.stream_network.depth, 2);  // its own default
  EXPECT_EQ(o.stream_network.input_context, 8);
  EXPECT_EQ(o.stream_network.max_epochs, 7);
  EXPECT_EQ(o.stream_network.learning_rate, 0.003);
  for (const auto* n : {&o.phone_network, &o.audio_network, &o.stream_network}) EXPECT_EQ(n->seed, 9u);
}
