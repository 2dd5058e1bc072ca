// VLMM as a PFSA: transitions, state inference, segmentation, log-loss.
#include "vlmm/vlmm.hpp"

#include <algorithm>
#include <cmath>

namespace talkhead {

int Vlmm::token_id(const std::string& token) const {
  auto it = token_ids_.find(token);
  return it == token_ids_.end() ? -1 : it->second;
}

std::string Vlmm::context_text(int state) const {
  std::string s;
  for (int t : contexts_[state]) s += (s.empty() ? "" : " ") + alphabet_[t];
  return s;
}

double Vlmm::probability(int state, int token) const {
  const std::size_t A = alphabet_.size();
  double ml = next_total_[state] ? static_cast<double>(next_[state][token]) / next_total_[state] : 1.0 / A;
  return (1.0 - A * options_.min_prob) * ml + options_.min_prob;
}

bool Vlmm::has_edge(int state, int token) const { return next_[state][token] > 0; }

int Vlmm::transition(int state, int token) const { return transitions_[state][token]; }

double Vlmm::initial(int state) const { return initial_[state]; }

int Vlmm::find_state(const std::vector<int>& context) const {
  auto it = index_.find(context);
  return it == index_.end() ? -1 : it->second;
}

void Vlmm::build_index() {
  token_ids_.clear();
  for (std::size_t i = 0; i < alphabet_.size(); ++i) token_ids_[alphabet_[i]] = static_cast<int>(i);
  index_.clear();
  for (std::size_t s = 0; s < contexts_.size(); ++s) index_[contexts_[s]] = static_cast<int>(s);
  const std::size_t A = alphabet_.size();
  transitions_.assign(contexts_.size(), std::vector<int>(A, kStart));
  for (std::size_t s = 0; s < contexts_.size(); ++s) {
    for (std::size_t x = 0; x < A; ++x) {
      std::vector<int> c = contexts_[s];
      c.push_back(static_cast<int>(x));
      if (c.size() > static_cast<std::size_t>(options_.max_memory)) c.erase(c.begin());
      // longest suffix first; single tokens are always states, so the loop ends there
      for (std::size_t drop = 0; drop < c.size(); ++drop) {
        int q = find_state(std::vector<int>(c.begin() + drop, c.end()));
        if (q >= 0) {
          transitions_[s][x] = q;
          break;
        }
      }
    }
  }
}

std::vector<int> Vlmm::infer_states(const TokenSequence& labels) const {
  std::vector<int> out(labels.size(), kStart);
  int state = kStart;
  for (std::size_t t = 0; t < labels.size(); ++t) {
    int x = token_id(labels[t]);
    if (x < 0) {
      state = kStart;
    } else {
      state = has_edge(state, x) ? transition(state, x) : transition(kStart, x);
    }
    out[t] = state;
  }
  return out;
}

std::vector<StateOccurrence> Vlmm::segment(const TokenSequence& labels) const {
  std::vector<int> states = infer_states(labels);
  std::vector<StateOccurrence> out;
  std::size_t end = labels.size();
  while (end > 0) {
    int s = states[end - 1];
    // memory <= frames since the last reset, so an occurrence never runs past frame 0
    std::size_t m = std::max<std::size_t>(1, memory(s));
    out.push_back({end - m, end, s});
    end -= m;
  }
  std::reverse(out.begin(), out.end());
  return out;
}

std::vector<std::vector<SubSequence>> Vlmm::training_subsequences(const std::vector<TokenSequence>& seqs) const {
  std::vector<std::vector<SubSequence>> out(contexts_.size());
  for (std::size_t i = 0; i < seqs.size(); ++i) {
    std::vector<int> states = infer_states(seqs[i]);
    for (std::size_t t = 0; t < states.size(); ++t) {
      if (states[t] == kStart) continue;
      std::size_t m = memory(states[t]);
      out[states[t]].push_back({i, t + 1 - m, t + 1});
    }
  }
  return out;
}

double Vlmm::log_loss(const std::vector<TokenSequence>& seqs) const {
  double bits = 0.0;
  std::size_t n = 0;
  for (const auto& seq : seqs) {
    int state = kStart;
    for (const auto& tok : seq) {
      int x = token_id(tok);
      ++n;
      if (x < 0) {
        bits -= std::log2(options_.min_prob);
        state = kStart;
        continue;
      }
      bits -= std::log2(probability(state, x));
      state = has_edge(state, x) ? transition(state, x) : transition(kStart, x);
    }
  }
  return n ? bits / n : 0.0;
}

}  // namespace talkhead
