// Registration of the CLI's subcommands. Each add_* function adds its subcommands to `app`
// and returns their actions; main() runs the action of the subcommand that was parsed.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

#include "core/error.hpp"

namespace talkhead::cli {

struct Action {
  CLI::App* command;
  std::function<int()> run;  // returns the exit code
};
using Actions = std::vector<Action>;

// Runs an options struct's validate(): values it rejects came from the command line, so they
// are usage errors (exit 2), reported before any work starts.
template <class Validate>
void check_options(Validate&& validate) {
  try {
    validate();
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
}

void add_corpus_commands(CLI::App& app, Actions& actions);
void add_audio_commands(CLI::App& app, Actions& actions);
void add_vlmm_commands(CLI::App& app, Actions& actions);
void add_label_command(CLI::App& app, Actions& actions);
void add_cues_command(CLI::App& app, Actions& actions);
void add_stream_command(CLI::App& app, Actions& actions);
void add_prepare_command(CLI::App& app, Actions& actions);
void add_aam_commands(CLI::App& app, Actions& actions);
void add_model_commands(CLI::App& app, Actions& actions);
void add_demo_command(CLI::App& app, Actions& actions);
void add_cache_commands(CLI::App& app, Actions& actions);
void add_serve_command(CLI::App& app, Actions& actions);

}  // namespace talkhead::cli
