#include "phonetics/sphinx_decoder.hpp"

#include <pocketsphinx.h>
#include <sphinxbase/err.h>
#include <sphinxbase/fe.h>
#include <sphinxbase/ckd_alloc.h>
#include <sphinxbase/feat.h>
#include <sphinxbase/jsgf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <type_traits>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/text.hpp"
#include "phonetics/phones.hpp"

namespace talkhead::detail {
namespace {

static_assert(std::is_same_v<mfcc_t, float>, "sphinxbase built with fixed-point features is not supported");

void silence_sphinx_logging() {
  static std::once_flag once;
  std::call_once(once, [] { err_set_logfp(nullptr); });
}


}  // namespace

std::filesystem::path default_acoustic_model() {
  if (const char* env = std::getenv("TALKHEAD_SPHINX_MODEL"); env && *env) return env;
  return "/usr/share/pocketsphinx/model/en-us/en-us";
}

SphinxDecoder::SphinxDecoder(const std::filesystem::path& model_dir, const PhoneSearch& search)
    : model_dir_(model_dir), search_(search) {
  init();
}

void SphinxDecoder::rebuild_if_used() {
  if (!used_) return;
  ps_free(ps_);
  ps_ = nullptr;
  used_ = false;
  init();
}

void SphinxDecoder::init() {
  const auto& model_dir = model_dir_;
  const auto& search = search_;
  const auto& phone_lm = search.lm;
  silence_sphinx_logging();
  if (!std::filesystem::exists(model_dir / "mdef"))
    throw InputError(model_dir.string(), "PocketSphinx acoustic model not found (install pocketsphinx-en-us, "
                                         "or set TALKHEAD_SPHINX_MODEL)");
  const std::string hmm = model_dir.string();
  // Fillers are not inserted by the decoder: grammars place optional silence themselves, so
  // silence can only fall between words, never inside one.
  cmd_ln_t* config = nullptr;
  if (phone_lm.empty()) {
    config = cmd_ln_init(nullptr, ps_args(), TRUE, "-hmm", hmm.c_str(), "-dict", "/dev/null", "-fsgusefiller", "no",
                         "-compallsen", search.all_senones ? "yes" : "no", "-bestpath", "no", "-remove_silence", "no", "-dither", "no", nullptr);
  } else {
    if (!std::filesystem::exists(phone_lm))
      throw InputError(phone_lm.string(), "PocketSphinx phone language model not found");
    const std::string lm = phone_lm.string();
    const std::string lw = std::to_string(search.language_weight), pip = std::to_string(search.insertion_penalty);
    // Wide beams as in the CMU phoneme-recognition tutorial; the language weight is an option.
    config = cmd_ln_init(nullptr, ps_args(), TRUE, "-hmm", hmm.c_str(), "-dict", "/dev/null", "-allphone", lm.c_str(),
                         "-allphone_ci", search.ci_phones ? "yes" : "no", "-lw", lw.c_str(), "-pip", pip.c_str(), "-beam", "1e-20", "-pbeam", "1e-20",
                         "-bestpath", "no", "-remove_silence", "no", "-dither", "no", nullptr);
  }
  if (!config) throw InputError(hmm, "PocketSphinx rejected the decoder configuration");
  // Always set: sphinxbase keeps the last warp it parsed and skips an equal one (core/parallel.hpp).
  const std::string warp = fmt::format("{}", search.frequency_warp);
  cmd_ln_set_str_r(config, "-warp_type", "inverse_linear");
  cmd_ln_set_str_r(config, "-warp_params", warp.c_str());
  {
    const std::lock_guard hold(sphinx_front_end_lock());
    ps_ = ps_init(config);
  }
  cmd_ln_free_r(config);
  if (!ps_) throw InputError(hmm, "PocketSphinx could not load the acoustic model");
  // feat.params asks for batch CMN per decoded chunk; cepstra() normalises over the whole
  // utterance instead, so the decoder must not normalise again.
  ps_get_feat(ps_)->cmn = CMN_NONE;
  ncep_ = fe_get_output_size(ps_get_fe(ps_));
  if (phone_lm.empty()) {
    std::vector<std::pair<std::string, std::string>> words;  // word, its phone
    for (const auto phone : phone_set()) words.emplace_back(to_lower(phone), phone);
    words.emplace_back(kStandInWord, "+SPN+");  // the model's spoken noise
    for (std::size_t i = 0; i < words.size(); ++i)  // the search is rebuilt after the last
      if (ps_add_word(ps_, words[i].first.c_str(), words[i].second.c_str(), i + 1 == words.size()) < 0)
        throw InputError(hmm, "the acoustic model lacks the phone " + words[i].second);
  }
}

SphinxDecoder::~SphinxDecoder() {
  if (ps_) ps_free(ps_);
}

Cepstra SphinxDecoder::cepstra(AudioReader& audio, AudioSummary* summary) {
  rebuild_if_used();
  used_ = true;
  *summary = AudioSummary{0, audio.sample_rate(), 0.0f};
  fe_t* fe = ps_get_fe(ps_);
  Cepstra out;
  out.ncep = ncep_;
  // 100 frames a second of the duration the container states: one allocation, as a rule.
  out.values.reserve(static_cast<std::size_t>(std::max(0.0, audio.expected_seconds()) * 100.0 + 2) * ncep_);
  constexpr std::size_t kPiece = 16000;  // samples read at a time
  constexpr int kRows = 128;             // frames computed at a time
  std::vector<float> samples(kPiece);
  std::vector<int16> pcm(kPiece);
  std::unique_ptr<mfcc_t*, void (*)(mfcc_t**)> rows(
      static_cast<mfcc_t**>(ckd_calloc_2d(kRows, ncep_, sizeof(mfcc_t))),  // sphinxbase's own 2-D layout
      [](mfcc_t** r) { ckd_free_2d(reinterpret_cast<void**>(r)); });
  bool failed = false;
  fe_start_utt(fe);
  while (const std::size_t n = audio.read(samples.data(), kPiece)) {
    for (std::size_t i = 0; i < n; ++i) {
      summary->peak = std::max(summary->peak, std::abs(samples[i]));
      pcm[i] = static_cast<int16>(std::clamp(std::lround(samples[i] * 32767.0), -32768L, 32767L));
    }
    summary->samples += n;
    const int16* p = pcm.data();
    std::size_t left = n;
    while (left > 0 && !failed) {
      int32 got = kRows, index = 0;
      if (fe_process_frames(fe, &p, &left, rows.get(), &got, &index) < 0) failed = true;
      for (int32 t = 0; t < got; ++t) out.values.insert(out.values.end(), rows.get()[t], rows.get()[t] + ncep_);
      if (got == 0) break;  // what is left waits inside fe for the next piece
    }
  }
  std::vector<mfcc_t> rest(ncep_);
  int32 nrest = 0;
  fe_end_utt(fe, rest.data(), &nrest);  // a last partial frame: not part of the utterance
  if (failed) out.values.clear();
  const int frames = out.frames();
  if (frames == 0) return out;
  std::vector<double> mean(ncep_, 0.0);
  for (int t = 0; t < frames; ++t)
    for (int c = 0; c < ncep_; ++c) mean[c] += out.row(t)[c];
  for (auto& m : mean) m /= frames;
  for (int t = 0; t < frames; ++t) {
    float* r = out.values.data() + static_cast<std::size_t>(t) * ncep_;
    for (int c = 0; c < ncep_; ++c) r[c] = static_cast<float>(r[c] - mean[c]);
  }
  return out;
}

std::vector<DecodedSegment> SphinxDecoder::decode_grammar(const Cepstra& ceps, int begin, int end,
                                                          const std::string& jsgf) {
  // What ps_set_jsgf_string does, with the parsed grammar freed: Debian's PocketSphinx
  // (5prealpha) leaks it, 40 KB a window of a long transcript (heaptrack: 4.9 MB in 10 min).
  std::unique_ptr<jsgf_t, void (*)(jsgf_t*)> grammar(jsgf_parse_string(jsgf.c_str(), nullptr),
                                                     [](jsgf_t* g) { jsgf_grammar_free(g); });
  jsgf_rule_t* rule = grammar ? jsgf_get_public_rule(grammar.get()) : nullptr;
  if (!rule) throw std::logic_error("PocketSphinx rejected a generated grammar: " + jsgf);
  fsg_model_t* fsg = jsgf_build_fsg(grammar.get(), rule, ps_get_logmath(ps_), cmd_ln_float32_r(ps_get_config(ps_), "-lw"));
  const int set = fsg ? ps_set_fsg(ps_, "align", fsg) : -1;
  if (fsg) fsg_model_free(fsg);  // the search holds its own reference
  if (set < 0 || ps_set_search(ps_, "align") < 0)
    throw std::logic_error("PocketSphinx rejected a generated grammar: " + jsgf);
  return run(ceps, begin, end);
}

std::vector<DecodedSegment> SphinxDecoder::decode_phones(const Cepstra& ceps, int begin, int end) {
  return run(ceps, begin, end);
}

std::vector<DecodedSegment> SphinxDecoder::run(const Cepstra& ceps, int begin, int end) {
  begin = std::max(begin, 0);
  end = std::min(end, ceps.frames());
  if (end - begin < 1) return {};
  used_ = true;
  std::vector<mfcc_t*> rows(end - begin);
  for (int t = begin; t < end; ++t) rows[t - begin] = const_cast<mfcc_t*>(ceps.row(t));
  ps_start_utt(ps_);
  ps_process_cep(ps_, rows.data(), static_cast<int>(rows.size()), FALSE, TRUE);
  ps_end_utt(ps_);
  std::vector<DecodedSegment> out;
  int32 score = 0;
  if (!ps_get_hyp(ps_, &score)) return out;
  last_score_ = score;
  for (ps_seg_t* seg = ps_seg_iter(ps_); seg; seg = ps_seg_next(seg)) {
    const char* word = ps_seg_word(seg);
    if (!word || word[0] == '(') continue;  // "(NULL)": a grammar's null transition, no frames
    DecodedSegment d;
    ps_seg_frames(seg, &d.first_frame, &d.last_frame);
    d.first_frame += begin;
    d.last_frame += begin;
    d.word = word;
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace talkhead::detail
