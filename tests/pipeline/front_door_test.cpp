// The front door's policy, once for every client: method names and aliases, the 68-point rule,
// params.csv back from disk, the JSON reports, synthesis into a directory.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>

#include "core/csv.hpp"
#include "core/error.hpp"
#include "pipeline/directory_synthesis.hpp"
#include "pipeline/params_csv.hpp"
#include "pipeline/reports.hpp"
#include "pipeline/training.hpp"
#include "cli_runner.hpp"
#include "small_model.hpp"
#include "test_paths.hpp"

using namespace talkhead;

TEST(HeldOutValidation, ATenthOfTwentyOrMoreSentencesByNameAndSeed) {
  std::vector<std::string> names;
  for (int k = 0; k < 19; ++k) names.push_back("s" + std::to_string(k));
  EXPECT_TRUE(held_out_validation(names, 1).empty()) << "fewer than 20: none held out";
  names.push_back("s19");
  const auto twenty = held_out_validation(names, 1);
  EXPECT_EQ(twenty.size(), 2u);
  EXPECT_TRUE(std::is_sorted(twenty.begin(), twenty.end()));
  for (int k = 20; k < 250; ++k) names.push_back(std::string("s").append(std::to_string(k)));
  const auto held = held_out_validation(names, 1);
  ASSERT_EQ(held.size(), 25u);
  EXPECT_EQ(held, held_out_validation(names, 1));
  EXPECT_NE(held, held_out_validation(names, 2)) << "another seed, other sentences";
  // Stable: the order of the names does not matter, and one more sentence moves at most one.
  std::vector<std::string> reversed(names.rbegin(), names.rend());
  std::vector<std::string> a, b;
  for (std::size_t i : held) a.push_back(names[i]);
  for (std::size_t i : held_out_validation(reversed, 1)) b.push_back(reversed[i]);
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);
  names.push_back("s250");
  std::vector<std::string> c;
  for (std::size_t i : held_out_validation(names, 1)) c.push_back(names[i]);
  std::sort(c.begin(), c.end());
  std::vector<std::string> common;
  std::set_intersection(a.begin(), a.end(), c.begin(), c.end(), std::back_inserter(common));
  EXPECT_GE(common.size(), 24u);
}

namespace {

const TalkingHeadModel& model() { return test::small_model(); }

}  // namespace

// One test process trains the small model once (seconds, minutes under the sanitizers): the
// policy that needs a model is checked in one test, part by part.
namespace {

void methods_resolve_by_name_or_alias() {
  const auto& m = model();
  EXPECT_EQ(m.method("optimise").name(), "ssgpdm-vlmm-optimise");
  EXPECT_EQ(m.method("predict").name(), "ssgpdm-vlmm-predict");
  EXPECT_EQ(m.paper_method(), "ssgpdm-vlmm-optimise");
  for (const auto& name : m.methods()) {
    EXPECT_EQ(m.method(name).name(), name);
    ASSERT_NE(find_method_type(name), nullptr) << name;  // every method a model holds is a registry row
  }
  EXPECT_EQ(m.find_method("ssgpdm-phoneme-optimise"), nullptr);  // a row this (vlmm) model does not hold
  try {
    m.method("dnn-windw");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dnn-window"), std::string::npos) << e.what();  // the list
  }
  // The SSGPDM's methods check their input width themselves (a caller of the Method alone).
  const Method& optimise = m.method("optimise");
  EXPECT_THROW(optimise.predict(Eigen::MatrixXd::Zero(5, 3), std::vector<std::string>(5, "AA"), {}), InputError);
  EXPECT_TRUE(optimise.fits(m.normalise_audio(FeatureMatrix::Zero(1, 20)).cols(), m.aam().params()));
  EXPECT_FALSE(optimise.fits(3, m.aam().params()));
}

// At the background pose, the points the AAM lacks are the background frame's; at another
// pose, they move with it exactly as the AAM's own points do.
void sixty_eight_points_follow_the_pose() {
  const auto& m = model();
  ASSERT_EQ(m.background_landmarks().rows(), 68);
  const Eigen::RowVectorXd params = Eigen::RowVectorXd::Zero(m.aam().params()) + m.mean_offset();
  const Shape at_background = m.landmarks68(params);
  const auto& ids = m.aam().points().indices;
  std::vector<bool> aam(68, false);
  for (int i : ids) aam[i] = true;
  for (int p = 0; p < 68; ++p)
    if (!aam[p]) {
      EXPECT_EQ(at_background.row(p), m.background_landmarks().row(p)) << p;
    }
  // Shifted by (10, -4) and scaled by 1.5 about the origin after the background pose.
  const Similarity shift{1.5, 0, 10, -4};
  const Similarity pose = m.background_pose().then(shift);
  const Shape moved = m.landmarks68(params, pose);
  for (int p = 0; p < 68; ++p) {
    const Eigen::Vector2d want = shift.apply(Eigen::Vector2d(at_background.row(p).transpose()));
    EXPECT_NEAR(moved(p, 0), want.x(), 1e-9) << p;
    EXPECT_NEAR(moved(p, 1), want.y(), 1e-9) << p;
  }
}

void params_csv_reads_back_and_names_a_bad_file() {
  const auto& aam = model().aam();
  const auto dir = test::temp_dir("front-door-params");
  Eigen::MatrixXd rows = Eigen::MatrixXd::Random(4, aam.params() + 5);
  for (Eigen::Index k = 0; k < rows.rows(); ++k) rows(k, aam.params() + 4) = static_cast<double>(k);  // state
  write_csv(dir / "params.csv", params_columns(aam, "state"), rows, true);
  const ParamsTable back = read_params_csv(dir / "params.csv", aam);
  EXPECT_EQ(back.params, rows.leftCols(aam.params()));  // 17 digits: exact
  ASSERT_EQ(back.poses.size(), 4u);
  EXPECT_EQ(back.poses[2].tx, rows(2, aam.params() + 2));
  write_csv(dir / "short.csv", {"c0", "c1"}, Eigen::MatrixXd::Zero(2, 2));
  try {
    read_params_csv(dir / "short.csv", aam);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("short.csv"), std::string::npos) << e.what();
  }
}

void reports_use_one_vocabulary() {
  const auto& m = model();
  const auto j = methods_json(m);
  EXPECT_EQ(j["methods"].size(), m.methods().size());
  ASSERT_EQ(j["types"].size(), m.methods().size());
  for (std::size_t i = 0; i < m.methods().size(); ++i) {
    EXPECT_EQ(j["types"][i]["name"], m.methods()[i]);
    EXPECT_EQ(j["types"][i]["context_frames"], m.method(m.methods()[i]).context_frames());
  }
  EXPECT_EQ(j["types"][0]["aliases"], nlohmann::json::array({"optimise"}));
  EXPECT_EQ(j["default_aligned"], "ssgpdm-vlmm-optimise");  // no stored scores: the paper's method
  Evaluation e;
  e.sentences = 3;
  MethodSummary s;
  s.name = "mean-face";
  s.sentences = 3;
  s.synthesis_seconds = 0.3;
  e.methods.push_back(s);
  const auto aligned = evaluation_json(e, LabelOrigin::aligned), recognised = evaluation_json(e, LabelOrigin::recognised);
  EXPECT_EQ(aligned["labels"], "aligned");
  EXPECT_EQ(recognised["labels"], "recognised");
  EXPECT_NEAR(aligned["methods"][0]["synthesis_s_per_sentence"].get<double>(), 0.1, 1e-12);
  EXPECT_EQ(method_types_json().size(), method_types().size());
}

}  // namespace

TEST(FrontDoor, PolicyOnAModel) {
  {
    SCOPED_TRACE("methods by name or alias");
    methods_resolve_by_name_or_alias();
  }
  {
    SCOPED_TRACE("68 points");
    sixty_eight_points_follow_the_pose();
  }
  {
    SCOPED_TRACE("params.csv");
    params_csv_reads_back_and_names_a_bad_file();
  }
  {
    SCOPED_TRACE("reports");
    reports_use_one_vocabulary();
  }
}

TEST(FrontDoor, SynthesisIntoADirectoryNamesTheMethodAndRefusesAFile) {
  const Animator animator(model());
  const auto dir = test::temp_dir("front-door-synth");
  SynthRequest r;
  r.method = "predict";
  const auto media = test::mini_corpus() / "video" / "bbaf3s.mpg";
  const auto labels = LabelSource::from_file(test::mini_corpus() / "align" / "bbaf3s.align");
  const DirectorySynthesis d = synthesize_to_directory(animator, media, labels, r, dir / "out");
  EXPECT_EQ(d.summary.method, "ssgpdm-vlmm-predict");  // the alias resolved
  EXPECT_EQ(d.summary.frames, 75u);
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "params.csv"));
  const auto j = synthesis_json(d, dir / "out");
  EXPECT_EQ(j["method"], "ssgpdm-vlmm-predict");
  EXPECT_EQ(j["labels"], "aligned");
  EXPECT_EQ(j["method_chosen_by"], "--method");
  test::put(dir / "file", "x");
  EXPECT_THROW(synthesize_to_directory(animator, media, labels, r, dir / "file"), InputError);
}

// The options every client trains with: the sharing rule applied, --paper's settings set.
TEST(FrontDoor, ResolvedTrainOptionsApplyTheRuleAndThePaper) {
  TrainRequest r;
  r.options.methods.phone_network.hidden = 40;
  r.options.seed = 3;
  const TrainOptions o = resolved_train_options(r);
  EXPECT_EQ(o.methods.audio_network.hidden, 40);
  EXPECT_EQ(o.methods.stream_network.seed, 3u);
  const auto j = train_options_json(o);
  EXPECT_EQ(j["dnn_window_audio"]["hidden"], 40);
  EXPECT_EQ(j["seed"], 3);
  r.paper = true;
  r.options.sgpdm.latent_dim = 3;
  EXPECT_EQ(resolved_train_options(r).sgpdm.latent_dim, 6);  // the paper's
  r.options.max_frames_per_state = -1;
  EXPECT_THROW(resolved_train_options(r), InputError);
}
