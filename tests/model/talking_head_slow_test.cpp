// The talking head's slower tests: each trains the small model (about 10 s) in its own process.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>

#include "core/atomic_file.hpp"
#include "core/binary.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "eval/evaluate.hpp"
#include "model/filter.hpp"
#include "model/talking_head.hpp"
#include "tiny_model.hpp"
#include "test_paths.hpp"

using namespace talkhead;
using talkhead::test::tiny;

namespace {

std::string test_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST(TalkingHead, EvaluationReportsBothMethods) {
  const auto& t = tiny();
  Evaluation e = evaluate({&t.model}, t.test, t.test_media, {}, {}, Cache());
  ASSERT_EQ(e.methods.size(), 10u);
  EXPECT_EQ(e.methods[0].name, "ssgpdm-vlmm-optimise");
  EXPECT_EQ(e.methods[1].name, "ssgpdm-vlmm-predict");
  EXPECT_EQ(e.methods[2].name, "mean-face");
  EXPECT_EQ(e.methods[3].name, "window-regression");
  EXPECT_EQ(e.methods[4].name, "phone-regression");
  EXPECT_EQ(e.methods[5].name, "voice-puppetry");
  EXPECT_EQ(e.methods[6].name, "dnn-window");
  EXPECT_EQ(e.methods[7].name, "dnn-window-audio");
  EXPECT_EQ(e.methods[8].name, "dnn-window-phones");
  EXPECT_EQ(e.methods[9].name, "dnn-stream");
  // The networks, even small and briefly trained on 10 sentences, beat the constant face.
  for (int k : {6, 7, 8, 9}) EXPECT_LT(e.methods[k].amse, e.methods[2].amse) << e.methods[k].name;
  for (const auto& m : e.methods) {
    EXPECT_TRUE(std::isfinite(m.amse) && std::isfinite(m.acc) && std::isfinite(m.nmse)) << m.name;
    // Every method but the constant face correlates with the real face: a model that has
    // learnt nothing (noise, a constant, a shuffled sentence) scores about 0. Here the SSGPDM's
    // and the linear and HMM methods reach 0.20-0.37; the networks, 32 units trained for 4
    // epochs on 10 sentences, 0.06-0.12 (their AMSE against the constant face is checked above).
    const bool network = m.name.rfind("dnn-", 0) == 0;
    if (m.name != "mean-face") {
      EXPECT_GT(m.acc, network ? 0.0 : 0.15) << m.name;
    }
  }
  EXPECT_EQ(e.methods[2].acc, 0.0);  // a constant prediction
  EXPECT_THROW(evaluate({&t.model}, t.test, t.test_media, {"ssgpdm-phoneme-optimise"}, {}, Cache()), InputError);
}

TEST(TalkingHead, ModelFileRoundTripGivesIdenticalSynthesis) {
  const auto& t = tiny();
  auto dir = test::temp_dir("thm");
  t.model.save(dir / "m.thm");
  TalkingHeadModel back = TalkingHeadModel::load(dir / "m.thm");
  const auto& d = t.test[0];
  EXPECT_EQ(back.synthesize(d.audio, d.labels, {}).features, t.model.synthesize(d.audio, d.labels, {}).features);
  ASSERT_EQ(back.methods(), t.model.methods());
  for (const auto& m : t.model.methods()) {
    const SynthesisResult a = t.model.animate(m, d.audio, d.labels), b = back.animate(m, d.audio, d.labels);
    EXPECT_EQ(a.method, m);
    EXPECT_EQ(a.features, b.features) << m;
    EXPECT_EQ(a.params, b.params) << m;
  }
  EXPECT_THROW(t.model.animate("dnn-windw", d.audio, d.labels), InputError);
  std::string bytes;
  {
    std::ifstream in(dir / "m.thm", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto expect_bad = [&](const std::string& name, std::string content, const std::string& what) {
    std::ofstream(dir / name, std::ios::binary) << content;
    try {
      TalkingHeadModel::load(dir / name);
      ADD_FAILURE() << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  std::uint64_t payload = 0;  // the model record: 20-byte header, payload, checksum
  std::memcpy(&payload, bytes.data() + 12, 8);
  std::string damaged = bytes;
  damaged[20 + payload / 2] ^= 1;
  expect_bad("damaged.thm", damaged, "checksum");
  std::string version = bytes;
  version[8] = 14;  // u32 version after the magic: one newer than this talkhead reads
  expect_bad("version.thm", version, "version 14");
  expect_bad("truncated.thm", bytes.substr(0, 100), "truncated");
  expect_bad("aam.thm", "THAAM\0\0\0" + std::string(40, 'x'), "bad magic");
}

// The state models are read on first use (model file v7): a load checks the model record,
// the first use of a state's model reads and checks that state's record, from the file as it
// was opened.
TEST(TalkingHead, StateModelsAreReadOnFirstUseAndCheckedThen) {
  const auto& t = tiny();
  auto dir = test::temp_dir("thm-lazy");
  t.model.save(dir / "m.thm");
  const std::string bytes = test_bytes(dir / "m.thm");
  std::uint64_t payload = 0;
  std::memcpy(&payload, bytes.data() + 12, 8);
  const std::size_t states_at = 20 + payload + 8;
  ASSERT_EQ(bytes.compare(states_at, 7, "THSGPDM"), 0);
  const auto& d = t.test[0];
  const Eigen::MatrixXd ridge = t.model.animate("window-regression", d.audio, d.labels).features;
  const SynthesisResult paper_result = t.model.synthesize(d.audio, d.labels, {});
  const Eigen::MatrixXd& paper = paper_result.features;

  std::string damaged = bytes;
  damaged[states_at + 40] ^= 1;  // inside the first state model's payload
  std::ofstream(dir / "state.thm", std::ios::binary) << damaged;
  const TalkingHeadModel lazy = TalkingHeadModel::load(dir / "state.thm");
  EXPECT_EQ(lazy.animate("window-regression", d.audio, d.labels).features, ridge);  // needs no state model
  EXPECT_EQ(lazy.reference_features(), t.model.reference_features());           // nor does the mouth range's sample
  EXPECT_EQ(t.model.reference_features().cols(), t.model.aam().params());
  for (int attempt = 0; attempt < 2; ++attempt) {  // reported at every use, not once
    try {
      lazy.sgpdm(0);
      ADD_FAILURE() << "a damaged state model was used";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("state.thm"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
    }
  }
  // Every other state's model reads as it is: each record is read, and checked, on its own.
  int others = 0;
  for (std::size_t s = 1; s < t.model.state_count(); ++s)
    if (t.model.model_of(static_cast<int>(s)) == static_cast<int>(s)) {
      EXPECT_EQ(lazy.sgpdm(static_cast<int>(s)).size(), t.model.sgpdm(static_cast<int>(s)).size());
      ++others;
    }
  EXPECT_GT(others, 0);
  EXPECT_THROW(TalkingHeadModel::read(damaged, "state.thm"), InputError);  // from bytes: all at once
  // A synthesis fails if, and only if, it uses the damaged state's model.
  const auto& used = paper_result.model_state;
  if (std::find(used.begin(), used.end(), 0) != used.end())
    EXPECT_THROW(TalkingHeadModel::load(dir / "state.thm").synthesize(d.audio, d.labels, {}), InputError);
  else
    EXPECT_EQ(TalkingHeadModel::load(dir / "state.thm").synthesize(d.audio, d.labels, {}).features, paper);

  std::ofstream(dir / "short.thm", std::ios::binary) << bytes.substr(0, bytes.size() - 10);
  EXPECT_THROW(TalkingHeadModel::load(dir / "short.thm"), InputError);
  std::ofstream(dir / "long.thm", std::ios::binary) << bytes + "x";
  EXPECT_THROW(TalkingHeadModel::load(dir / "long.thm"), InputError);

  // Replaced after the load (as write_file_atomic does): the model reads the file it opened.
  std::ofstream(dir / "replaced.thm", std::ios::binary) << bytes;
  const TalkingHeadModel replaced = TalkingHeadModel::load(dir / "replaced.thm");
  write_file_atomic(dir / "replaced.thm", "not a model any more");
  EXPECT_EQ(replaced.synthesize(d.audio, d.labels, {}).features, paper);
  // Cut short in place after the load: an InputError at first use, not a crash.
  std::ofstream(dir / "cut.thm", std::ios::binary) << bytes;
  const TalkingHeadModel cut = TalkingHeadModel::load(dir / "cut.thm");
  std::filesystem::resize_file(dir / "cut.thm", states_at + 100);
  EXPECT_THROW(cut.sgpdm(0), InputError);
}

// A crafted file with a correct checksum: sizes that disagree with each other are load errors
//, not reads out of bounds at synthesis.
TEST(TalkingHead, ConsistentChecksumWithInconsistentSizesIsALoadError) {
  const auto& t = tiny();
  auto dir = test::temp_dir("crafted");
  t.model.save(dir / "m.thm");
  const std::string bytes = test_bytes(dir / "m.thm");
  auto rechecksum = [](std::string b) {  // the outer record: 20-byte header, payload, checksum
    std::uint64_t n = 0;
    std::memcpy(&n, b.data() + 12, 8);
    const std::uint64_t sum = record_checksum(std::string_view(b.data() + 20, n));
    std::memcpy(b.data() + 20 + n, &sum, 8);
    return b;
  };
  EXPECT_NO_THROW(TalkingHeadModel::read(rechecksum(bytes), "same.thm"));
  // window-regression's k (after its name and an empty alphabet) no longer matches its weights.
  std::string k_changed = bytes;
  const auto at = k_changed.find("window-regression") + std::string("window-regression").size() + 8;
  std::int32_t k = 0;
  std::memcpy(&k, k_changed.data() + at, 4);
  k += 1;
  std::memcpy(k_changed.data() + at, &k, 4);
  try {
    TalkingHeadModel::read(rechecksum(k_changed), "crafted.thm");
    ADD_FAILURE() << "loaded a baseline whose window does not match its weights";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("crafted.thm"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("window-regression"), std::string::npos) << e.what();
  }
}

// The SSGPDM's levers as options: the audio and viseme context windows change what the state
// models see; synthesis stays finite and of the right shape, survives the model file and is
// repeatable.
TEST(TalkingHead, AudioAndLabelContextOptionsTrainRepeatablyAndRoundTrip) {
  const auto [data, media] = test::mini_training(6);
  TrainOptions o = test::quick_train_options();
  o.audio_context = 2;
  o.label_context = 4;
  o.label_step = 2;  // offsets -4 -2 0 2 4: 5 x 13 visemes
  o.sgpdm.dynamics_snr = 1e4;
  TrainReport report;
  TalkingHeadModel a = TalkingHeadModel::train(data, media, o, Cache(), &report);
  TalkingHeadModel b = TalkingHeadModel::train(data, media, o, Cache());
  EXPECT_EQ(a.audio_context(), 2);
  EXPECT_EQ(a.sgpdm(0).audio_params().log_w.size(), 5 * data[0].audio.cols() + 5 * 13);
  EXPECT_EQ(a.label_context(), 4);
  ASSERT_EQ(report.state_models.size(), report.trained);
  for (const auto& s : report.state_models) {
    EXPECT_GE(s.frames, o.min_frames_per_state);
    EXPECT_LE(s.frames, o.max_frames_per_state);
    EXPECT_LE(s.iterations, 15);
    EXPECT_LE(s.final_objective, s.initial_objective);
  }
  const auto& d = data[5];  // a training sentence: the options, not generalisation, are tested
  auto ra = a.synthesize(d.audio, d.labels, {});
  EXPECT_EQ(ra.features.rows(), static_cast<Eigen::Index>(d.frames));
  EXPECT_EQ(ra.features.cols(), a.aam().params());
  EXPECT_TRUE(ra.features.allFinite());
  EXPECT_EQ(ra.features, b.synthesize(d.audio, d.labels, {}).features);
  auto dir = test::temp_dir("ctx");
  a.save(dir / "a.thm");
  EXPECT_EQ(TalkingHeadModel::load(dir / "a.thm").synthesize(d.audio, d.labels, {}).features, ra.features);
  o.audio_context = 26;
  EXPECT_THROW(o.validate(), InputError);
  o.audio_context = 0;
  o.label_step = 0;
  EXPECT_THROW(o.validate(), InputError);
}

// A lever of the SSGPDM: every frame of a state instead of a capped sample, the state models
// with more frames than `inducing` sparse; repeatable and unchanged by the model file.
TEST(TalkingHead, InducingPointOptionTrainsSparseStateModelsRepeatably) {
  const auto [data, media] = test::mini_training(6);
  TrainOptions o = test::quick_train_options();
  o.max_frames_per_state = 100000;
  o.sgpdm.inducing = 16;
  o.methods.networks = false;
  TrainReport report;
  TalkingHeadModel a = TalkingHeadModel::train(data, media, o, Cache(), &report);
  TalkingHeadModel b = TalkingHeadModel::train(data, media, o, Cache());
  int sparse = 0, exact = 0;
  for (const auto& s : report.state_models) (s.frames > 16 ? sparse : exact)++;
  EXPECT_GT(sparse, 0);
  EXPECT_GT(exact, 0);
  for (std::size_t s = 0; s < a.state_count(); ++s) {
    const auto& gp = a.sgpdm(static_cast<int>(s));
    EXPECT_EQ(gp.inducing().rows(), gp.size() > 16 ? 16 : 0) << "state " << s;
  }
  const auto& d = data[5];
  auto ra = a.synthesize(d.audio, d.labels, {});
  EXPECT_TRUE(ra.features.allFinite());
  EXPECT_EQ(ra.features, b.synthesize(d.audio, d.labels, {}).features);
  auto dir = test::temp_dir("inducing");
  a.save(dir / "a.thm");
  EXPECT_EQ(TalkingHeadModel::load(dir / "a.thm").synthesize(d.audio, d.labels, {}).features, ra.features);
}

// Levers of the SSGPDM: back-constraints, and the paper's own configuration (SCG, 4
// prototypes per phone + 1 of silence); each trains repeatably and survives the model file.
TEST(TalkingHead, BackConstraintsAndThePapersConfigurationTrainRepeatably) {
  const auto [data, media] = test::mini_training(6);
  for (const bool paper : {false, true}) {
    SCOPED_TRACE(paper);
    TrainOptions o = test::quick_train_options();
    o.methods.networks = false;
    o.methods.sparse_sgpdm_on = false;
    if (paper) {
      o.use_paper_configuration();
      EXPECT_EQ(o.prototypes.per_phone, 4);
      EXPECT_EQ(o.prototypes.silence, 1);
    } else {
      o.sgpdm.back_constraints = true;
    }
    const TalkingHeadModel a = TalkingHeadModel::train(data, media, o, Cache());
    const TalkingHeadModel b = TalkingHeadModel::train(data, media, o, Cache());
    for (std::size_t s = 0; s < a.state_count(); ++s) {
      const auto& gp = a.sgpdm(static_cast<int>(s));
      EXPECT_EQ(gp.back_constraint().enabled(), !paper) << "state " << s;
      EXPECT_EQ(gp.options().optimiser, paper ? gp::Optimiser::scg : gp::Optimiser::lbfgs);
    }
    const auto& d = data[5];
    SynthesisOptions so;
    so.first_point_prior = true;
    const auto ra = a.synthesize(d.audio, d.labels, so);
    EXPECT_TRUE(ra.features.allFinite());
    EXPECT_EQ(ra.features, b.synthesize(d.audio, d.labels, so).features);
    EXPECT_NE(ra.features, a.synthesize(d.audio, d.labels, {}).features);  // the prior has a say
    auto dir = test::temp_dir("levers");
    a.save(dir / "a.thm");
    EXPECT_EQ(TalkingHeadModel::load(dir / "a.thm").synthesize(d.audio, d.labels, so).features, ra.features);
  }
}

TEST(TalkingHead, BadSynthesisInputs) {
  const auto& t = tiny();
  const auto& d = t.test[0];
  // Labels and audio of different lengths.
  auto fewer = d.labels;
  fewer.resize(fewer.size() / 2);
  EXPECT_THROW(t.model.synthesize(d.audio, fewer, {}), InputError);
  // No speech at all.
  std::vector<FrameLabel> silence(d.labels.size(), {"SIL", "sil"});
  try {
    t.model.synthesize(d.audio, silence, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no speech"), std::string::npos);
  }
  // A phone never seen in training: synthesis goes on with the start state's model.
  auto odd = d.labels;
  odd[30].phone = "ZH";
  odd[31].phone = "ZH";
  SynthesisResult r = t.model.synthesize(d.audio, odd, {});
  EXPECT_TRUE(r.features.allFinite());
  if (t.model.vlmm().token_id("ZH") < 0) {
    EXPECT_EQ(r.unseen_phone_frames, 2u);
    EXPECT_EQ(r.frame_state[30], Vlmm::kStart);
  }
  // Audio with other coefficients than the model's.
  FeatureMatrix narrow = d.audio.leftCols(13);
  EXPECT_THROW(t.model.synthesize(narrow, d.labels, {}), InputError);
}
