#include "methods/registry.hpp"

#include <algorithm>

#include <chrono>
#include <exception>

#include "audio/mfcc.hpp"
#include "core/error.hpp"
#include "core/failpoint.hpp"
#include "methods/regression.hpp"
#include "methods/stream_network.hpp"
#include "methods/voice_puppetry.hpp"
#include "methods/window_networks.hpp"

namespace talkhead {
namespace {

MethodType ssgpdm_row(const std::string& switching, const std::string& algorithm, const std::string& summary) {
  MethodType t;
  t.name = "ssgpdm-" + switching + "-" + algorithm;
  t.aliases = {algorithm};
  t.summary = summary;
  t.reads_phones = true;
  t.state_models = true;
  return t;
}

MethodType trained_row(std::string name, std::string summary, bool audio, bool phones) {
  MethodType t;
  t.name = std::move(name);
  t.summary = std::move(summary);
  t.reads_audio = audio;
  t.reads_phones = phones;
  return t;
}

std::vector<MethodType> make_table() {
  std::vector<MethodType> rows = {
      ssgpdm_row("vlmm", "optimise", "the paper's SSGPDM, VLMM switching, Algorithm 1 (sequential optimisation)"),
      ssgpdm_row("vlmm", "predict", "the paper's SSGPDM, VLMM switching, Algorithm 2 (sequential prediction)"),
      ssgpdm_row("phoneme", "optimise", "the SSGPDM with one state per phone, Algorithm 1"),
      ssgpdm_row("phoneme", "predict", "the SSGPDM with one state per phone, Algorithm 2"),
  };
  auto always = [](const MethodOptions&) { return true; };

  MethodType mean = trained_row("mean-face", "the training mean of the face, every frame", false, false);
  mean.wanted = always;
  mean.train = [](const MethodTrainingData& t, const MethodTrainingData&, const MethodOptions&) {
    return train_mean_face(t);
  };
  mean.read = read_mean_face;
  rows.push_back(mean);

  for (const char* name : {"window-regression", "phone-regression"}) {
    const bool phones = std::string(name) == "phone-regression";
    MethodType r = trained_row(name, phones ? "ridge regression from a window of one-hot phones"
                                            : "ridge regression from a window of MFCC frames",
                               !phones, phones);
    r.wanted = always;
    r.train = [n = std::string(name)](const MethodTrainingData& t, const MethodTrainingData& v,
                                      const MethodOptions&) { return train_regression(n, t, v); };
    r.read = [n = std::string(name)](BinaryReader& in) { return read_regression(n, in); };
    rows.push_back(r);
  }

  MethodType vp = trained_row("voice-puppetry", "Brand's Voice Puppetry: an HMM of the face driven by the audio",
                              true, false);
  vp.wanted = always;
  vp.train = [](const MethodTrainingData& t, const MethodTrainingData& v, const MethodOptions&) {
    return train_voice_puppetry(t, v);
  };
  vp.read = read_voice_puppetry;
  rows.push_back(vp);

  MethodType dw = trained_row("dnn-window", "sliding-window network from the phones (and the MFCC)", true, true);
  dw.wanted = [](const MethodOptions& o) { return o.networks; };
  dw.train = [](const MethodTrainingData& t, const MethodTrainingData& v, const MethodOptions& o) {
    return train_window_network("dnn-window", t, v, o.phone_network, o.phone_network_audio, o.network_coefficients);
  };
  dw.read = [](BinaryReader& in) { return read_window_network("dnn-window", in); };
  dw.own_core = true;
  dw.learns_other_voices = true;
  rows.push_back(dw);

  MethodType da = trained_row("dnn-window-audio", "sliding-window network from the MFCC alone", true, false);
  da.wanted = dw.wanted;
  da.train = [](const MethodTrainingData& t, const MethodTrainingData& v, const MethodOptions& o) {
    return train_window_network("dnn-window-audio", t, v, o.audio_network, false, o.network_coefficients);
  };
  da.read = [](BinaryReader& in) { return read_window_network("dnn-window-audio", in); };
  da.own_core = true;
  da.learns_other_voices = true;
  rows.push_back(da);

  MethodType dp = trained_row("dnn-window-phones",
                              "sliding-window network from the phones alone, for a voice not the speaker's (text-to-speech)",
                              false, true);
  dp.wanted = [](const MethodOptions& o) { return o.networks && o.phones_network_on; };
  dp.train = [](const MethodTrainingData& t, const MethodTrainingData& v, const MethodOptions& o) {
    return train_window_network("dnn-window-phones", t, v, o.phone_network);
  };
  dp.read = [](BinaryReader& in) { return read_window_network("dnn-window-phones", in); };
  dp.own_core = true;
  rows.push_back(dp);

  MethodType dc = trained_row("dnn-conv", "temporal convolutional network over the utterance from the phones and the MFCC",
                              true, true);
  dc.wanted = [](const MethodOptions&) { return false; };
  dc.train = [](const MethodTrainingData& t, const MethodTrainingData& v, const MethodOptions& o) {
    return train_conv_network(t, v, o.conv_network, o.network_coefficients);
  };
  dc.read = read_conv_network;
  dc.own_core = true;
  dc.learns_other_voices = true;
  rows.push_back(dc);

  MethodType ds = trained_row("dnn-stream", "causal network for live audio (120 ms of look-ahead)", true, false);
  ds.wanted = [](const MethodOptions& o) { return o.networks && o.stream_network_on; };
  ds.train = [](const MethodTrainingData& t, const MethodTrainingData& v, const MethodOptions& o) {
    return train_stream_network(t, v, o.stream_network, o.stream_lookahead, o.network_coefficients);
  };
  ds.read = read_stream_network;
  ds.own_core = true;
  ds.learns_other_voices = true;
  rows.push_back(ds);

  MethodType sp = trained_row("sgpdm-sparse", "one whole-corpus SGPDM with inducing points", true, true);
  sp.wanted = [](const MethodOptions& o) { return o.sparse_sgpdm_on; };
  sp.train = [](const MethodTrainingData& t, const MethodTrainingData&, const MethodOptions& o) {
    return train_sparse_sgpdm(t, o.sparse_sgpdm);
  };
  sp.read = read_sparse_sgpdm;
  rows.push_back(sp);
  return rows;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

const std::vector<MethodType>& method_types() {
  static const std::vector<MethodType> table = make_table();
  return table;
}

const MethodType* find_method_type(const std::string& name) {
  for (const auto& t : method_types())
    if (t.name == name) return &t;
  for (const auto& t : method_types())
    for (const auto& a : t.aliases)
      if (a == name) return &t;
  return nullptr;
}

std::string method_type_list() {
  std::string out;
  for (const auto& t : method_types()) out += (out.empty() ? "" : ", ") + t.name;
  return out;
}

void MethodOptions::share_network_options(std::uint64_t seed) {
  const int audio_context = audio_network.input_context;
  audio_network = phone_network;
  audio_network.input_context = audio_context;
  phone_network.seed = audio_network.seed = seed;
  const auto& shared = phone_network;
  stream_network.dropout = shared.dropout;
  stream_network.learning_rate = shared.learning_rate;
  stream_network.schedule = shared.schedule;
  stream_network.weight_decay = shared.weight_decay;
  stream_network.batch = shared.batch;
  stream_network.max_epochs = shared.max_epochs;
  stream_network.patience = shared.patience;
  stream_network.seed = shared.seed;
  conv_network.seed = shared.seed;
}

bool MethodOptions::trains(const MethodType& row) const {
  if (only.empty()) return row.wanted ? row.wanted(*this) : true;
  return std::find(only.begin(), only.end(), row.name) != only.end();
}

void MethodOptions::validate() const {
  for (const auto& name : only) {
    const MethodType* t = find_method_type(name);
    if (!t || t->name != name)
      throw InputError("--methods", "no method is called '" + name + "'; methods: " + method_type_list());
  }
  phone_network.validate();
  audio_network.validate();
  stream_network.validate();
  conv_network.validate();
  sparse_sgpdm.validate();
  if (stream_network.output_context != 0 || stream_lookahead < 0 || stream_lookahead > stream_network.input_context)
    throw InputError("options", "the stream network needs no output context and a look-ahead within its input context");
  if (network_coefficients < 0 || network_coefficients > MfccOptions{}.num_ceps)
    throw InputError("options", "the networks' MFCC coefficients must be 0 (all) or 1.." +
                                    std::to_string(MfccOptions{}.num_ceps));
  if (voice_shifts.size() > 16) throw InputError("options", "at most 16 voice shifts");
  for (const auto& v : voice_shifts) v.validate();
}

MethodPtr train_method(const MethodType& row, const MethodTrainingData& train, const MethodTrainingData& validation,
                       const MethodOptions& options) {
  try {
    failpoint("method");
    return row.train(train, validation, options);
  } catch (...) {
    throw item_error(row.name, "training it");
  }
}

std::vector<MethodPtr> train_methods(const MethodTrainingData& train, const MethodTrainingData& validation,
                                     const MethodOptions& options,
                                     std::vector<std::pair<std::string, double>>* seconds) {
  options.validate();
  std::vector<const MethodType*> rows;
  for (const auto& t : method_types())
    if (t.train && options.trains(t)) rows.push_back(&t);
  std::vector<MethodPtr> out(rows.size());
  std::vector<double> took(rows.size(), 0);
  // A method that fails names itself (item_error): a library's exception or running out of
  // memory becomes the one-line error the user sees.
  auto train_row = [&](std::size_t k) {
    const auto t0 = std::chrono::steady_clock::now();
    out[k] = train_method(*rows[k], train, validation, options);
    took[k] = seconds_since(t0);
  };
  // In table order; consecutive rows that train on one core each run two side by side.
  for (std::size_t a = 0; a < rows.size();) {
    if (!rows[a]->own_core) {
      train_row(a++);
      continue;
    }
    std::size_t b = a;
    while (b < rows.size() && rows[b]->own_core) ++b;
    std::vector<std::exception_ptr> errors(b - a);
#pragma omp parallel for schedule(dynamic, 1) num_threads(2)
    for (std::size_t k = a; k < b; ++k) {
      try {
        train_row(k);
      } catch (...) {  // nothing may leave the parallel region
        errors[k - a] = std::current_exception();
      }
    }
    for (const auto& e : errors)
      if (e) std::rethrow_exception(e);
    a = b;
  }
  if (seconds)
    for (std::size_t k = 0; k < rows.size(); ++k) seconds->emplace_back(rows[k]->name, took[k]);
  return out;
}

MethodPtr read_method(BinaryReader& r) {
  const std::string name = r.string();
  for (const auto& t : method_types())
    if (t.name == name && t.read) return t.read(r);
  r.fail("names an unknown method '" + name + "'");
}

}  // namespace talkhead
