// VLMM persistence as JSON.
//
// {"format": "talkhead-vlmm", "version": 1,
//  "options": {"max_memory", "threshold", "min_count", "min_prob"},
//  "alphabet": [token, ...],
//  "states": [{"context": [token, ...oldest first], "count": n, "next": {token: count},
//              "initial": p}, ...]}   state 0 is the empty start context
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "vlmm/vlmm.hpp"

namespace talkhead {
namespace {

std::uint64_t count_of(const nlohmann::json& v, const std::string& origin) {
  if (!v.is_number_unsigned()) throw InputError(origin, "count " + v.dump() + " is not a non-negative integer");
  std::uint64_t c = v.get<std::uint64_t>();
  if (c > 0xffffffffULL) throw InputError(origin, "count " + v.dump() + " is implausibly large");
  return c;
}

}  // namespace

std::string Vlmm::to_json() const {
  nlohmann::json j;
  j["format"] = "talkhead-vlmm";
  j["version"] = 1;
  j["options"] = {{"max_memory", options_.max_memory}, {"threshold", options_.threshold},
                  {"min_count", options_.min_count}, {"min_prob", options_.min_prob}};
  j["alphabet"] = alphabet_;
  auto& states = j["states"] = nlohmann::json::array();
  for (std::size_t s = 0; s < contexts_.size(); ++s) {
    nlohmann::json ctx = nlohmann::json::array(), next = nlohmann::json::object();
    for (int t : contexts_[s]) ctx.push_back(alphabet_[t]);
    for (std::size_t x = 0; x < alphabet_.size(); ++x)
      if (next_[s][x]) next[alphabet_[x]] = next_[s][x];
    states.push_back({{"context", ctx}, {"count", counts_[s]}, {"next", next}, {"initial", initial_[s]}});
  }
  return j.dump(1);
}

Vlmm Vlmm::from_json(const std::string& text, const std::string& origin) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    throw InputError(origin, "not a VLMM file (not valid JSON)");
  }
  try {
    if (!j.is_object() || j.value("format", "") != "talkhead-vlmm") throw InputError(origin, "not a VLMM file");
    if (j.at("version").get<int>() != 1)
      throw InputError(origin, "VLMM file version " + j.at("version").dump() + ", this talkhead reads version 1");
    Vlmm m;
    const auto& o = j.at("options");
    m.options_ = {o.at("max_memory").get<int>(), o.at("threshold").get<double>(), o.at("min_count").get<int>(),
                  o.at("min_prob").get<double>()};
    m.alphabet_ = j.at("alphabet").get<std::vector<std::string>>();
    if (m.alphabet_.empty()) throw InputError(origin, "VLMM file has an empty alphabet");
    for (std::size_t i = 0; i < m.alphabet_.size(); ++i)
      if (!m.token_ids_.emplace(m.alphabet_[i], static_cast<int>(i)).second)
        throw InputError(origin, "token '" + m.alphabet_[i] + "' appears twice in the alphabet");
    m.options_.validate(m.alphabet_.size());
    for (const auto& s : j.at("states")) {
      std::vector<int> ctx;
      for (const auto& tok : s.at("context")) {
        auto it = m.token_ids_.find(tok.get<std::string>());
        if (it == m.token_ids_.end()) throw InputError(origin, "state uses token '" + tok.get<std::string>() + "' not in the alphabet");
        ctx.push_back(it->second);
      }
      if (static_cast<int>(ctx.size()) > m.options_.max_memory) throw InputError(origin, "state longer than max_memory");
      std::vector<std::uint32_t> next(m.alphabet_.size(), 0);
      std::uint64_t total = 0;
      for (auto& [tok, c] : s.at("next").items()) {
        auto it = m.token_ids_.find(tok);
        if (it == m.token_ids_.end()) throw InputError(origin, "next-token count for unknown token '" + tok + "'");
        next[it->second] = static_cast<std::uint32_t>(count_of(c, origin));
        total += next[it->second];
      }
      double init = s.at("initial").get<double>();
      if (!(init >= 0 && init <= 1)) throw InputError(origin, "initial probability out of [0, 1]");
      m.contexts_.push_back(std::move(ctx));
      m.counts_.push_back(count_of(s.at("count"), origin));
      m.next_.push_back(std::move(next));
      m.next_total_.push_back(total);
      m.initial_.push_back(init);
    }
    if (m.contexts_.empty() || !m.contexts_[0].empty()) throw InputError(origin, "state 0 must be the empty start context");
    for (std::size_t s = 1; s < m.contexts_.size(); ++s)
      if (m.contexts_[s].empty()) throw InputError(origin, "only state 0 may be empty");
    m.build_index();
    if (m.index_.size() != m.contexts_.size()) throw InputError(origin, "duplicate states");
    for (std::size_t x = 0; x < m.alphabet_.size(); ++x)
      if (m.find_state({static_cast<int>(x)}) < 0)
        throw InputError(origin, "token '" + m.alphabet_[x] + "' has no single-token state");
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(origin, std::string("malformed VLMM file (") + e.what() + ")");
  }
}

void Vlmm::save(const std::filesystem::path& path) const { write_file_atomic(path, to_json() + "\n"); }

Vlmm Vlmm::load(const std::filesystem::path& path) { return from_json(read_file(path), path.string()); }

}  // namespace talkhead
