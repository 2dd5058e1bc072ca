// talkhead aam build | fit | render
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/frontend_options.hpp"
#include "cli/json_output.hpp"
#include "core/cache.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/progress.hpp"
#include "model/talking_head.hpp"
#include "frontend/visual.hpp"
#include <talkhead/talkhead.hpp>
#include "render/render.hpp"

namespace talkhead::cli {
namespace {

struct AamCommand {
  std::string corpus, split, output, model, params, audio, background, png_dir, points = "lower-face";
  bool json = false;
  AamOptions aam;
  PrototypeOptions prototypes;
  FrontEndArgs frontend;
};

std::vector<SentenceFiles> sentences_of(const AamCommand& c) {
  Corpus corpus = scan_corpus(c.corpus);
  auto s = c.split.empty() ? corpus.sentences : read_split(c.split, corpus);
  if (s.empty()) throw InputError(c.corpus, "no sentences");
  return s;
}

int build(AamCommand& c) {
  const auto t0 = std::chrono::steady_clock::now();
  check_options([&] {
    c.aam.points = PointSet::parse(c.points);
    c.aam.validate();
    c.prototypes.validate();
  });
  auto sentences = sentences_of(c);
  auto prepared = prepare(sentences, c.frontend.options(), c.frontend.cache(), c.frontend.skip_bad);
  std::vector<std::filesystem::path> media;
  for (const auto& d : prepared.sentences)
    for (const auto& s : sentences)
      if (s.name == d.name) media.push_back(s.media);
  auto prototypes = select_prototypes(prepared.sentences, c.prototypes);
  AamBuildReport report;
  AppearanceModel aam = build_appearance_model(media, prototypes, c.aam, &report);
  aam.save(c.output);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json j = {{"prototypes", report.prototypes}, {"prototypes_without_face", report.no_face},
                      {"points", aam.points().size()},  {"shape_modes", aam.shape_modes()},
                      {"texture_modes", aam.texture_modes()}, {"params", aam.params()},
                      {"texture_pixels", aam.warp().pixel_count()}, {"seconds", seconds}};
  if (c.json) print_json(j);
  else
    std::cerr << "aam: " << report.prototypes << " prototypes, " << aam.shape_modes() << " shape + "
              << aam.texture_modes() << " texture modes -> " << aam.params() << " combined parameters -> " << c.output
              << "\n";
  return 0;
}

int fit(const AamCommand& c) {
  auto sentences = sentences_of(c);
  AppearanceModel aam = AppearanceModel::load(c.model);
  if (!c.output.empty()) std::filesystem::create_directories(c.output);
  std::vector<std::filesystem::path> media;
  for (const auto& s : sentences) media.push_back(s.media);
  // Fits are cached by media and model bytes; a sentence without a face fails on its own.
  std::vector<std::string> errors;
  auto all = fit_sentences(aam, media, c.frontend.cache(), &errors);
  std::vector<std::optional<SentenceFit>> fits(sentences.size());
  for (std::size_t i = 0; i < sentences.size(); ++i)
    if (errors[i].empty()) fits[i] = std::move(all[i]);
  std::size_t frames = 0, failed = 0, ok = 0;
  double rmse = 0, psnr = 0;
  nlohmann::json bad = nlohmann::json::array();
  for (std::size_t i = 0; i < sentences.size(); ++i) {
    if (!fits[i]) {
      bad.push_back(errors[i]);
      std::cerr << "talkhead: " << (c.frontend.skip_bad ? "skipped: " : "error: ") << errors[i] << "\n";
      continue;
    }
    const auto& f = *fits[i];
    frames += f.failed.size();
    failed += std::count(f.failed.begin(), f.failed.end(), true);
    rmse += f.landmark_rmse;
    psnr += f.psnr_db;
    ++ok;
    if (!c.output.empty()) {
      const auto base = std::filesystem::path(c.output) / sentences[i].name;
      write_csv(base.string() + ".params.csv", params_columns(aam, "failed"), fit_params_table(f), true);
      write_csv(base.string() + ".landmarks.csv", {"frame", "point", "x", "y"}, fit_landmarks_table(f));
    }
  }
  nlohmann::json j = {{"sentences", ok},
                      {"frames", frames},
                      {"failed_frames", failed},
                      {"params", aam.params()},
                      {"landmark_rmse_px", ok ? rmse / ok : 0.0},
                      {"psnr_db", ok ? psnr / ok : 0.0},
                      {"unusable", bad}};
  if (c.json) print_json(j);
  else
    std::cout << "sentences        " << ok << "\nframes           " << frames << " (" << failed << " without a face)\n"
              << "params           " << aam.params() << "\nlandmark RMSE    " << j["landmark_rmse_px"].get<double>()
              << " px (fit vs detector)\nPSNR             " << j["psnr_db"].get<double>() << " dB (inside the face)\n";
  return bad.empty() || c.frontend.skip_bad ? 0 : 1;
}


// Parameters from a params.csv (c0..; pose columns optional) drawn onto a background frame.
int render(const AamCommand& c) {
  AppearanceModel aam = AppearanceModel::load(c.model);
  const ParamsTable table = read_params_csv(c.params, aam);
  const std::string background_media = !c.background.empty() ? c.background : c.audio;
  if (background_media.empty()) throw UsageError("give --background (or --audio with video) for the frame to draw on");
  // No poses: placed by the face in the background's first frame.
  const std::vector<RgbImage> images = render_on_media(aam, table.params, table.poses, background_media);
  if (!c.png_dir.empty()) {
    std::filesystem::create_directories(c.png_dir);
    char name[32];
    for (std::size_t k = 0; k < images.size(); ++k) {
      std::snprintf(name, sizeof name, "frame%05zu.png", k);
      write_png(std::filesystem::path(c.png_dir) / name, images[k]);
    }
  }
  if (c.output.empty()) return 0;
  write_video(c.output, images, c.audio);
  std::cerr << "aam render: " << images.size() << " frames -> " << c.output << "\n";
  return 0;
}

}  // namespace

void add_aam_commands(CLI::App& app, Actions& actions) {
  auto c = std::make_shared<AamCommand>();
  auto* aam = app.add_subcommand("aam", "Active Appearance Model: build, fit, render");
  aam->require_subcommand(1);

  auto* b = aam->add_subcommand("build", "Build an AAM from automatically marked-up prototype frames");
  b->add_option("CORPUS", c->corpus, "Corpus directory")->required();
  b->add_option("--split", c->split, "Sentences to draw prototypes from (e.g. splits/train.txt)");
  b->add_option("-o,--output", c->output, "Model file to write")->required();
  b->add_option("--points", c->points, "Point set: lower-face, all, or indices like 0-16,27-35,48-67")
      ->capture_default_str();
  b->add_option("--variance", c->aam.variance_kept, "Variance kept by each PCA")->capture_default_str();
  b->add_option("--per-phone", c->prototypes.per_phone, "Prototype frames per phone")->capture_default_str();
  b->add_option("--silence", c->prototypes.silence, "Prototype frames of silence")->capture_default_str();
  b->add_option("--seed", c->prototypes.seed, "Seed of the prototype draw")->capture_default_str();
  b->add_option("--texture-scale", c->aam.texture_scale, "Reference frame size relative to the faces")
      ->capture_default_str();
  b->add_flag("--json", c->json, "Print a JSON summary");
  c->frontend.add_to(b);
  actions.push_back({b, [c] { return build(*c); }});

  auto* f = aam->add_subcommand("fit", "Fit the AAM to every frame of a corpus");
  f->add_option("CORPUS", c->corpus, "Corpus directory")->required();
  f->add_option("--model", c->model, "AAM file from 'aam build'")->required();
  f->add_option("--split", c->split, "Only these sentences");
  f->add_option("-o,--output", c->output, "Directory for NAME.params.csv and NAME.landmarks.csv");
  f->add_flag("--json", c->json, "Print a JSON summary");
  c->frontend.add_to(f);
  actions.push_back({f, [c] { return fit(*c); }});

  auto* r = aam->add_subcommand("render", "Render AAM parameters as video on a background frame");
  r->add_option("--model", c->model, "AAM file")->required();
  r->add_option("--params", c->params, "CSV with columns c0.. (and pose_a, pose_b, pose_tx, pose_ty)")->required();
  r->add_option("--audio", c->audio, "Media whose audio track goes into the video (and whose first frame is "
                                     "the background unless --background)");
  r->add_option("--background", c->background, "Media whose first frame is drawn on");
  r->add_option("-o,--output", c->output, "MP4 file to write");
  r->add_option("--png-dir", c->png_dir, "Also write each frame as DIR/frameNNNNN.png");
  actions.push_back({r, [c] { return render(*c); }});
}

}  // namespace talkhead::cli
