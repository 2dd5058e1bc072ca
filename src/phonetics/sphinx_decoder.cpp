#include "phonetics/sphinx_decoder.hpp"

#include <pocketsphinx.h>
#include <sphinxbase/err.h>
#include <sphinxbase/fe.h>
#include <sphinxbase/feat.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <type_traits>

#include "core/error.hpp"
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

std::filesystem::path default_phone_lm() {
  return default_acoustic_model().parent_path() / "en-us-phone.lm.bin";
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
                         "-bestpath", "no", "-remove_silence", "no", "-dither", "no", nullptr);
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
  ps_ = ps_init(config);
  cmd_ln_free_r(config);
  if (!ps_) throw InputError(hmm, "PocketSphinx could not load the acoustic model");
  // feat.params asks for batch CMN per decoded chunk; cepstra() normalises over the whole
  // utterance instead, so the decoder must not normalise again.
  ps_get_feat(ps_)->cmn = CMN_NONE;
  ncep_ = fe_get_output_size(ps_get_fe(ps_));
  if (phone_lm.empty()) {
    auto phones = phone_set();
    for (std::size_t i = 0; i < phones.size(); ++i) {
      std::string word = to_lower(phones[i]);
      if (ps_add_word(ps_, word.c_str(), std::string(phones[i]).c_str(), i + 1 == phones.size()) < 0)
        throw InputError(hmm, "the acoustic model lacks the phone " + std::string(phones[i]));
    }
  }
}

SphinxDecoder::~SphinxDecoder() {
  if (ps_) ps_free(ps_);
}

Cepstra SphinxDecoder::cepstra(const Audio& audio) {
  rebuild_if_used();
  used_ = true;
  std::vector<int16> pcm(audio.samples.size());
  for (std::size_t i = 0; i < pcm.size(); ++i)
    pcm[i] = static_cast<int16>(std::clamp(std::lround(audio.samples[i] * 32767.0), -32768L, 32767L));
  fe_t* fe = ps_get_fe(ps_);
  mfcc_t** block = nullptr;
  int32 nframes = 0;
  fe_start_utt(fe);
  int rc = fe_process_utt(fe, pcm.data(), pcm.size(), &block, &nframes);
  std::vector<mfcc_t> rest(ncep_);
  int32 nrest = 0;
  fe_end_utt(fe, rest.data(), &nrest);
  if (rc < 0 || nframes <= 0) {
    if (block) fe_free_2d(block);
    return {};
  }
  Cepstra out(nframes, std::vector<float>(ncep_));
  std::vector<double> mean(ncep_, 0.0);
  for (int t = 0; t < nframes; ++t)
    for (int c = 0; c < ncep_; ++c) {
      out[t][c] = block[t][c];
      mean[c] += block[t][c];
    }
  fe_free_2d(block);
  for (auto& m : mean) m /= nframes;
  for (auto& row : out)
    for (int c = 0; c < ncep_; ++c) row[c] = static_cast<float>(row[c] - mean[c]);
  return out;
}

std::vector<DecodedSegment> SphinxDecoder::decode_grammar(const Cepstra& ceps, int begin, int end,
                                                          const std::string& jsgf) {
  if (ps_set_jsgf_string(ps_, "align", jsgf.c_str()) < 0 || ps_set_search(ps_, "align") < 0)
    throw std::logic_error("PocketSphinx rejected a generated grammar: " + jsgf);
  return run(ceps, begin, end);
}

std::vector<DecodedSegment> SphinxDecoder::decode_phones(const Cepstra& ceps, int begin, int end) {
  return run(ceps, begin, end);
}

std::vector<DecodedSegment> SphinxDecoder::run(const Cepstra& ceps, int begin, int end) {
  begin = std::max(begin, 0);
  end = std::min<int>(end, static_cast<int>(ceps.size()));
  if (end - begin < 1) return {};
  used_ = true;
  std::vector<mfcc_t*> rows(end - begin);
  for (int t = begin; t < end; ++t) rows[t - begin] = const_cast<mfcc_t*>(ceps[t].data());
  ps_start_utt(ps_);
  ps_process_cep(ps_, rows.data(), static_cast<int>(rows.size()), FALSE, TRUE);
  ps_end_utt(ps_);
  std::vector<DecodedSegment> out;
  int32 score = 0;
  if (!ps_get_hyp(ps_, &score)) return out;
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
