// VLMM training: suffix-tree counts, eq. (13) pruning, closure into a PFSA state set.
#include <algorithm>
#include <cmath>
#include <set>

#include "core/error.hpp"
#include "vlmm/vlmm.hpp"

namespace talkhead {
namespace {

struct Node {
  std::uint64_t count = 0;
  std::vector<std::uint32_t> next;  // next-token counts
  std::uint64_t next_total = 0;
};

using Context = std::vector<int>;
using Tree = std::map<Context, Node>;

double smoothed(const Node& n, int token, double min_prob, std::size_t alphabet) {
  double ml = n.next_total ? static_cast<double>(n.next[token]) / n.next_total : 1.0 / alphabet;
  return (1.0 - alphabet * min_prob) * ml + min_prob;
}

// Eq. (13): P(sw) * sum_s' P(s'|sw) log(P(s'|sw) / P(s'|w)), with smoothed estimates.
double kl_gain(const Node& child, const Node& parent, double total_tokens, const VlmmOptions& o, std::size_t A) {
  double gain = 0.0;
  for (std::size_t s = 0; s < A; ++s) {
    double p = smoothed(child, static_cast<int>(s), o.min_prob, A);
    double q = smoothed(parent, static_cast<int>(s), o.min_prob, A);
    gain += p * std::log(p / q);
  }
  return child.count / total_tokens * gain;
}

Tree count_contexts(const std::vector<Context>& seqs, int max_memory, std::size_t A) {
  Tree tree;
  Node& root = tree[{}];
  root.next.assign(A, 0);
  for (const auto& seq : seqs) {
    for (std::size_t t = 0; t < seq.size(); ++t) {
      ++root.count;
      ++root.next[seq[t]];  // the empty context predicts every token
      ++root.next_total;
      for (std::size_t len = 1; len <= std::min<std::size_t>(max_memory, t + 1); ++len) {
        Node& n = tree[Context(seq.begin() + (t + 1 - len), seq.begin() + t + 1)];
        if (n.next.empty()) n.next.assign(A, 0);
        ++n.count;
        if (t + 1 < seq.size()) {
          ++n.next[seq[t + 1]];
          ++n.next_total;
        }
      }
    }
  }
  return tree;
}

// Nodes kept after pruning: every single token, and longer contexts seen often enough whose
// gain over their parent (suffix without the oldest token) passes the threshold, or that
// have a kept extension (so that the kept set stays a tree).
std::set<Context> prune(const Tree& tree, const VlmmOptions& o, std::size_t A) {
  std::set<Context> kept, has_kept_child;
  const double total = static_cast<double>(tree.at({}).count);
  for (int len = o.max_memory; len >= 1; --len) {
    for (const auto& [ctx, node] : tree) {
      if (static_cast<int>(ctx.size()) != len) continue;
      Context parent(ctx.begin() + 1, ctx.end());
      bool keep = len == 1 || has_kept_child.count(ctx) ||
                  (node.count >= static_cast<std::uint64_t>(o.min_count) &&
                   kl_gain(node, tree.at(parent), total, o, A) >= o.threshold);
      if (keep) {
        kept.insert(ctx);
        has_kept_child.insert(parent);
      }
    }
  }
  return kept;
}

// Ron et al.'s PFSA needs tau(s, x) = longest suffix of s+x among the states to equal the
// longest suffix of the whole history. That holds when the state set is closed under taking
// suffixes and prefixes; prefixes of kept contexts are added (they were counted: each
// occurrence of a context contains one of its prefix).
void close_states(std::set<Context>& states) {
  std::vector<Context> work(states.begin(), states.end());
  while (!work.empty()) {
    Context c = std::move(work.back());
    work.pop_back();
    if (c.size() < 2) continue;
    for (Context d : {Context(c.begin(), c.end() - 1), Context(c.begin() + 1, c.end())})
      if (states.insert(d).second) work.push_back(d);
  }
}

}  // namespace

void VlmmOptions::validate(std::size_t alphabet_size) const {
  if (max_memory < 1 || max_memory > 64) throw InputError("options", "max memory must be between 1 and 64");
  if (!(threshold >= 0) || !std::isfinite(threshold)) throw InputError("options", "threshold must be >= 0");
  if (min_count < 1) throw InputError("options", "min count must be >= 1");
  if (!(min_prob > 0) || min_prob * alphabet_size >= 1.0)
    throw InputError("options", "min probability must be in (0, 1/alphabet size)");
}

Vlmm Vlmm::train(const std::vector<TokenSequence>& sequences, const VlmmOptions& options) {
  Vlmm m;
  m.options_ = options;
  std::set<std::string> tokens;
  for (const auto& s : sequences) tokens.insert(s.begin(), s.end());
  if (tokens.empty()) throw InputError("labels", "no tokens to train a VLMM on");
  m.alphabet_.assign(tokens.begin(), tokens.end());
  for (std::size_t i = 0; i < m.alphabet_.size(); ++i) m.token_ids_[m.alphabet_[i]] = static_cast<int>(i);
  options.validate(m.alphabet_.size());
  const std::size_t A = m.alphabet_.size();

  std::vector<Context> seqs;
  for (const auto& s : sequences) {
    Context c;
    for (const auto& tok : s) c.push_back(m.token_ids_.at(tok));
    if (!c.empty()) seqs.push_back(std::move(c));
  }
  Tree tree = count_contexts(seqs, options.max_memory, A);
  std::set<Context> states = prune(tree, options, A);
  close_states(states);

  std::vector<Context> ordered(states.begin(), states.end());
  std::stable_sort(ordered.begin(), ordered.end(), [](const Context& a, const Context& b) { return a.size() < b.size(); });
  ordered.insert(ordered.begin(), Context{});
  for (const auto& c : ordered) {
    const Node& n = tree.at(c);
    m.contexts_.push_back(c);
    m.counts_.push_back(n.count);
    m.next_.push_back(n.next);
    m.next_total_.push_back(n.next_total);
  }
  m.build_index();
  m.initial_.assign(m.contexts_.size(), 0.0);
  for (const auto& s : seqs) m.initial_[m.transition(kStart, s[0])] += 1.0;
  for (double& p : m.initial_) p /= seqs.size();
  return m;
}

}  // namespace talkhead
