// talkhead vlmm train | states | segment | eval
#include <iomanip>
#include <iostream>

#include "cli/commands.hpp"
#include "cli/frontend_options.hpp"
#include "cli/model_tables.hpp"
#include "core/error.hpp"
#include "corpus/label_files.hpp"
#include "vlmm/vlmm.hpp"

namespace talkhead::cli {
namespace {

struct VlmmCommand {
  std::vector<std::string> inputs;
  std::string split, model, output;
  VlmmOptions options;
};

// LABELS: label files, or a corpus directory (all sentences, or --split), whose sentences
// get phone labels per frame from the front end (forced alignment of GRID word timings,
// cached) — the tokens the talking head is trained on.
std::vector<TokenSequence> read_sequences(const std::vector<std::string>& inputs, const std::string& split) {
  std::vector<TokenSequence> out;
  for (const auto& in : inputs) {
    if (std::filesystem::is_directory(in)) {
      FrontEndArgs args;
      for (const auto& d : prepare_corpus(in, split, args).sentences) {
        TokenSequence t;
        for (const auto& l : d.labels) t.push_back(l.phone);
        out.push_back(std::move(t));
      }
    } else {
      out.push_back(frame_tokens(read_label_file(in)));
    }
  }
  return out;
}

int train(const VlmmCommand& c) {
  // The floor's bound depends on the alphabet, which Vlmm::train checks once it is known.
  check_options([&] { c.options.validate(1); });
  Vlmm m = Vlmm::train(read_sequences(c.inputs, c.split), c.options);
  m.save(c.output);
  std::cerr << "vlmm: " << m.state_count() - 1 << " states over " << m.alphabet().size() << " tokens -> " << c.output
            << "\n";
  return 0;
}

int states(const VlmmCommand& c) {
  Vlmm m = Vlmm::load(c.model);
  for (std::size_t s = 1; s < m.state_count(); ++s) std::cout << m.context_text(s) << '\t' << m.count(s) << '\n';
  return 0;
}

int segment(const VlmmCommand& c) {
  Vlmm m = Vlmm::load(c.model);
  auto seqs = read_sequences(c.inputs, c.split);
  for (const auto& seq : seqs) {
    for (const auto& o : m.segment(seq)) {
      std::string tokens = o.state == Vlmm::kStart ? seq[o.start] : m.context_text(o.state);
      std::cout << o.start << '\t' << o.end << '\t' << tokens << '\n';
    }
  }
  return 0;
}

// Log-loss of the VLMM and, given --train, of fixed-order Markov models of orders
// 1..max_memory trained on those labels (every context kept, the VLMM's smoothing; a context
// unseen in training backs off to its longest seen suffix).
int eval(const VlmmCommand& c, const std::vector<std::string>& train_inputs, const std::string& train_split) {
  Vlmm m = Vlmm::load(c.model);
  auto test = read_sequences(c.inputs, c.split);
  std::cout << std::fixed << std::setprecision(4) << "model\tstates\tbits_per_token\n"
            << "vlmm\t" << m.state_count() - 1 << '\t' << m.log_loss(test) << '\n';
  if (train_inputs.empty()) return 0;
  auto train = read_sequences(train_inputs, train_split);
  for (int order = 1; order <= m.options().max_memory; ++order) {
    VlmmOptions o = m.options();
    o.max_memory = order;
    o.threshold = 0.0;
    o.min_count = 1;
    Vlmm fixed = Vlmm::train(train, o);
    std::cout << "order-" << order << '\t' << fixed.state_count() - 1 << '\t' << fixed.log_loss(test) << '\n';
  }
  return 0;
}

}  // namespace

void add_vlmm_commands(CLI::App& app, Actions& actions) {
  auto* vlmm = app.add_subcommand("vlmm", "Variable length Markov model over per-frame phone labels");
  vlmm->require_subcommand(1);
  auto c = std::make_shared<VlmmCommand>();

  auto* tr = vlmm->add_subcommand("train", "Train a VLMM on label files or a corpus directory");
  tr->add_option("LABELS", c->inputs, "Label files (.lab, .TextGrid, .align) or a corpus directory")->required();
  tr->add_option("--split", c->split, "With a corpus directory: only these sentences");
  tr->add_option("--max-memory", c->options.max_memory, "Longest context in frames")->capture_default_str();
  tr->add_option("--threshold", c->options.threshold, "Pruning threshold on the eq. (13) gain")->capture_default_str();
  tr->add_option("--min-count", c->options.min_count, "Drop contexts seen fewer times")->capture_default_str();
  tr->add_option("--min-prob", c->options.min_prob, "Smoothing floor of every next-token probability")->capture_default_str();
  tr->add_option("-o,--output", c->output, "VLMM JSON file to write")->required();
  actions.push_back({tr, [c] { return train(*c); }});

  auto* st = vlmm->add_subcommand("states", "Print one state per line: TOKENS<TAB>COUNT");
  st->add_option("VLMM", c->model, "VLMM JSON file")->required();
  actions.push_back({st, [c] { return states(*c); }});

  auto* sg = vlmm->add_subcommand("segment", "Print state occurrences START<TAB>END<TAB>TOKENS (END exclusive)");
  sg->add_option("VLMM", c->model, "VLMM JSON file")->required();
  sg->add_option("LABELS", c->inputs, "Label files or a corpus directory")->required();
  sg->add_option("--split", c->split, "With a corpus directory: only these sentences");
  actions.push_back({sg, [c] { return segment(*c); }});

  auto train_inputs = std::make_shared<std::vector<std::string>>();
  auto train_split = std::make_shared<std::string>();
  auto* ev = vlmm->add_subcommand("eval", "Held-out log-loss (bits per token), VLMM against fixed orders");
  ev->add_option("VLMM", c->model, "VLMM JSON file")->required();
  ev->add_option("LABELS", c->inputs, "Held-out label files or a corpus directory")->required();
  ev->add_option("--split", c->split, "With a corpus directory: the held-out sentences");
  ev->add_option("--train", *train_inputs, "Training labels for the fixed-order comparison models");
  ev->add_option("--train-split", *train_split, "With a training corpus directory: its sentences");
  actions.push_back({ev, [c, train_inputs, train_split] { return eval(*c, *train_inputs, *train_split); }});
}

}  // namespace talkhead::cli
