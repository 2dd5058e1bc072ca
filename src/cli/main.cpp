// talkhead: speech-driven facial animation with switching shared GPDMs (see README.md).
#include <cstdio>
#include <iostream>

#include "cli/commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "media/media_source.hpp"

namespace {

bool parsed(CLI::App* app) {
  for (CLI::App* a = app; a; a = a->get_parent())
    if (!a->parsed()) return false;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace talkhead;
  install_signal_cleanup();
  CLI::App app{"talkhead: speech-driven facial animation (switching shared Gaussian process dynamical models)"};
  app.set_version_flag("--version", std::string("talkhead ") + TALKHEAD_VERSION);
  bool quiet = false;
  int verbose = 0;
  app.add_flag("-q,--quiet", quiet, "No progress bars, warnings and errors only");
  app.add_flag("-v,--verbose", verbose, "More log output (repeat for debug)");
  double max_media_seconds = kDefaultMaxMediaSeconds;
  app.add_option("--max-media-seconds", max_media_seconds,
                 "Longest audio or video any command reads, in seconds (longer media is an error)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.fallthrough();  // the global options may follow the command too
  app.require_subcommand(1);
  cli::Actions actions;
  cli::add_corpus_commands(app, actions);
  cli::add_audio_commands(app, actions);
  cli::add_label_command(app, actions);
  cli::add_cues_command(app, actions);
  cli::add_stream_command(app, actions);
  cli::add_prepare_command(app, actions);
  cli::add_aam_commands(app, actions);
  cli::add_model_commands(app, actions);
  cli::add_vlmm_commands(app, actions);
  cli::add_demo_command(app, actions);
  cli::add_cache_commands(app, actions);
  cli::add_serve_command(app, actions);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "talkhead: usage error: " << e.what() << " (see --help)\n";
    return 2;
  }
  init_logging(quiet ? spdlog::level::warn : verbose >= 2 ? spdlog::level::debug : spdlog::level::info);
  Progress::set_quiet(quiet);
  set_default_max_media_seconds(max_media_seconds);
  try {
    // The deepest parsed subcommand with an action runs.
    const cli::Action* chosen = nullptr;
    for (const auto& a : actions)
      if (parsed(a.command)) chosen = &a;
    if (!chosen) throw UsageError("no command given");
    return chosen->run();
  } catch (const UsageError& e) {
    std::cerr << "talkhead: usage error: " << e.what() << "\n";
    return 2;
  } catch (const InputError& e) {
    std::cerr << "talkhead: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "talkhead: internal error: " << e.what() << "\n";
    return 3;
  }
}
