// Variable length Markov model over per-frame labels (Ron, Singer & Tishby 1996, "The power
// of amnesia"), as used by section 2.2 and 4.1-4.2.1 of the SSGPDM-VLMM paper.
//
// Tokens are strings (per-frame phone labels at 25 Hz). A state is a context: the last M
// tokens, oldest first, 1 <= M <= max_memory. The model is trained as a prediction suffix
// tree, pruned by the weighted Kullback-Leibler gain of eq. (13) and a minimum count, then
// turned into a PFSA whose transition function maps (state, token) to the longest suffix of
// state+token that is a state.
#pragma once
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace talkhead {

struct VlmmOptions {
  int max_memory = 4;       // longest context, in frames (chosen by held-out log-loss on phones; docs/methods.md)
  double threshold = 1e-4;  // eq. (13) gain below which a context is pruned (nats, weighted)
  int min_count = 3;        // contexts seen fewer times are dropped
  double min_prob = 1e-3;   // smoothing floor gamma_min of every next-token probability
  // Throws InputError("options", ...) if out of range.
  void validate(std::size_t alphabet_size) const;
};

using TokenSequence = std::vector<std::string>;

// One state occurrence of a segmentation: frames [start, end) belong to `state`.
struct StateOccurrence {
  std::size_t start = 0, end = 0;
  int state = 0;
};

// One training sub-sequence of a state (section 4.1): frames [start, end) of sequence `sequence`.
struct SubSequence {
  std::size_t sequence = 0, start = 0, end = 0;
};

class Vlmm {
 public:
  // Trains on many sequences at once. Requires at least one non-empty sequence.
  static Vlmm train(const std::vector<TokenSequence>& sequences, const VlmmOptions& options);

  const VlmmOptions& options() const { return options_; }
  const std::vector<std::string>& alphabet() const { return alphabet_; }
  // Token id, or -1 if the token was never seen in training.
  int token_id(const std::string& token) const;

  std::size_t state_count() const { return contexts_.size(); }
  // The start state: the empty context (memory 0); its distribution is the unigram.
  static constexpr int kStart = 0;
  const std::vector<int>& context(int state) const { return contexts_[state]; }
  std::string context_text(int state) const;  // tokens space-separated, oldest first
  std::size_t memory(int state) const { return contexts_[state].size(); }
  // How many times the context occurred in training.
  std::uint64_t count(int state) const { return counts_[state]; }
  // Smoothed P(token | state); token must be a valid id.
  double probability(int state, int token) const;
  // Whether `token` was ever seen after `state` in training (the PFSA has an edge for it).
  bool has_edge(int state, int token) const;
  // tau: the longest suffix of context(state)+token that is a state.
  int transition(int state, int token) const;
  // Initial distribution s over states: the share of training sequences whose first frame is in it.
  double initial(int state) const;
  // The state of a context given as tokens, or -1.
  int find_state(const std::vector<int>& context) const;

  // Forward pass of section 4.2.1: the state after each frame's token, resetting to the start
  // state (forgetting all memory) where the current state has no edge for the next token.
  // A token never seen in training also resets; its frame gets the start state.
  std::vector<int> infer_states(const TokenSequence& labels) const;
  // Backtracking of section 4.2.1: non-overlapping occurrences covering every frame once,
  // each of its state's memory length (1 for frames in the start state), in frame order.
  std::vector<StateOccurrence> segment(const TokenSequence& labels) const;
  // Section 4.1: for every frame t of every sequence, the memory(state_t) frames ending at t
  // form one sub-sequence of state_t. Indexed by state.
  std::vector<std::vector<SubSequence>> training_subsequences(const std::vector<TokenSequence>& sequences) const;

  // Held-out log-loss in bits per token: -log2 P(x_t | state_{t-1}), the start state for the
  // first token; unseen tokens cost -log2(min_prob).
  double log_loss(const std::vector<TokenSequence>& sequences) const;

  // JSON persistence (format "talkhead-vlmm", version 1; documented in docs/formats.md).
  std::string to_json() const;
  static Vlmm from_json(const std::string& text, const std::string& origin);
  void save(const std::filesystem::path& path) const;
  static Vlmm load(const std::filesystem::path& path);

 private:
  void build_index();
  VlmmOptions options_;
  std::vector<std::string> alphabet_;
  std::map<std::string, int> token_ids_;
  std::vector<std::vector<int>> contexts_;           // per state, oldest first
  std::vector<std::uint64_t> counts_;                // context occurrences
  std::vector<std::vector<std::uint32_t>> next_;     // per state, next-token counts
  std::vector<std::uint64_t> next_total_;
  std::vector<double> initial_;
  std::map<std::vector<int>, int> index_;
  std::vector<std::vector<int>> transitions_;        // [state][token]
};

}  // namespace talkhead
