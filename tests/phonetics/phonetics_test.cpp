#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include "audio/voice_shift.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "corpus/labels.hpp"
#include "phonetics/labeler.hpp"
#include "phonetics/phones.hpp"
#include "test_paths.hpp"

using namespace talkhead;

namespace {

std::filesystem::path mini_align(const std::string& name) {
  return test::mini_corpus() / "align" / (name + ".align");
}

Pronunciation speech_of(const PhoneAlignment& a) {
  Pronunciation p;
  for (const auto& s : a)
    if (s.phone != "SIL") p.push_back(s.phone);
  return p;
}

void expect_tidy(const PhoneAlignment& a) {
  ASSERT_FALSE(a.empty());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_LT(a[i].start, a[i].end);
    EXPECT_TRUE(is_phone(a[i].phone)) << a[i].phone;
    if (i) {
      EXPECT_GE(a[i].start, a[i - 1].end - 1e-9);
    }
    if (a[i].phone == "SIL" && a[i].word != kUnmatchedWord) {  // unmatched speech may have no phone
      EXPECT_EQ(a[i].word, "sil");
    }
    if (i && a[i].phone == "SIL" && a[i - 1].phone == "SIL") EXPECT_NE(a[i].word, a[i - 1].word);  // merged
  }
}

}  // namespace

TEST(Visemes, ThirteenClassesCoverEveryPhoneOnce) {
  ASSERT_EQ(viseme_classes().size(), 13u);
  std::multiset<std::string> members;
  for (const auto& v : viseme_classes())
    for (const auto& p : split_ws(std::string(v.phones))) members.insert(p);
  EXPECT_EQ(members.size(), phone_set().size());
  for (auto p : phone_set()) EXPECT_EQ(members.count(std::string(p)), 1u) << p;
  EXPECT_EQ(viseme_of("P"), viseme_of("M"));
  EXPECT_NE(viseme_of("P"), viseme_of("F"));
  EXPECT_EQ(std::string(viseme_classes()[viseme_of("SIL")].name), "silence");
  EXPECT_THROW(viseme_of("XX"), std::invalid_argument);
}

TEST(Dictionary, CmudictVariantsAndLetterNames) {
  auto dict = shared_dictionary();
  EXPECT_GT(dict->size(), 100000u);
  auto with = dict->pronunciations("With");
  ASSERT_EQ(with.size(), 2u);
  EXPECT_EQ(with[0], (Pronunciation{"W", "IH", "DH"}));
  EXPECT_EQ(with[1], (Pronunciation{"W", "IH", "TH"}));
  EXPECT_EQ(dict->pronunciations("a").front(), (Pronunciation{"EY"}));  // the letter, before "AH"
  EXPECT_EQ(dict->pronunciations("a").size(), 2u);
  EXPECT_EQ(dict->pronunciations("w").front(), (Pronunciation{"D", "AH", "B", "AH", "L", "Y", "UW"}));
  EXPECT_TRUE(dict->pronunciations("qzxvbnm").empty());
}

TEST(Dictionary, RejectsBadFiles) {
  auto dir = test::temp_dir("dict");
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  };
  EXPECT_THROW(PronouncingDictionary::load(write("empty.dict", "")), InputError);
  EXPECT_THROW(PronouncingDictionary::load(write("nophones.dict", "hello\n")), InputError);
  try {
    PronouncingDictionary::load(write("badphone.dict", "hello HH EH L Q OW\n"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("badphone.dict: line 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PronouncingDictionary::load(dir / "missing.dict"), InputError);
  auto ok = PronouncingDictionary::load(write("ok.dict", "hello HH AH0 L OW1\nhello(2) HH EH0 L OW1\n"));
  EXPECT_EQ(ok.pronunciations("HELLO").size(), 2u);
  EXPECT_EQ(ok.size(), 1u);
  ok.add("Hello", {"HH", "AH", "L", "OW"});  // already there: no new variant, no new word
  ok.add("world", {"W", "ER", "L", "D"});
  EXPECT_EQ(ok.pronunciations("hello").size(), 2u);
  EXPECT_EQ(ok.pronunciations("WORLD"), (std::vector<Pronunciation>{{"W", "ER", "L", "D"}}));
  EXPECT_EQ(ok.size(), 2u);
  // Sorted lookup: words out of order in the file, variants kept in file order.
  auto mixed = PronouncingDictionary::load(write("mixed.dict", "zoo Z UW1\nab AE1 B\nzoo(2) Z OW1\naa AA1\n"));
  EXPECT_EQ(mixed.pronunciations("zoo"), (std::vector<Pronunciation>{{"Z", "UW"}, {"Z", "OW"}}));
  EXPECT_EQ(mixed.pronunciations("aa"), (std::vector<Pronunciation>{{"AA"}}));
  EXPECT_EQ(mixed.size(), 3u);
}

TEST(FrameLabels, WordMajorityThenItsPhone) {
  // Frames of 40 ms. Frame 1 [0.04, 0.08): word "at" covers 30 ms of it (AE 10 + T 20), "bin"'s
  // N 10 ms: the frame belongs to "at", and takes T, at's larger phone in it.
  PhoneAlignment a = {{0.00, 0.05, "N", "bin"}, {0.05, 0.06, "AE", "at"}, {0.06, 0.08, "T", "at"},
                      {0.08, 0.20, "SIL", "sil"}};
  auto f = frame_labels(a, 6);
  ASSERT_EQ(f.size(), 6u);
  EXPECT_EQ(f[0].phone, "N");
  EXPECT_EQ(f[1].word, "at");
  EXPECT_EQ(f[1].phone, "T");
  EXPECT_EQ(f[2].phone, "SIL");
  EXPECT_EQ(f[5].word, "sil");  // past every phone: silence
}

TEST(PhoneAligner, GridWordsStayInsideTheirSpans) {
  Labeler labeler;
  Audio audio = decode_audio(test::mini_video("bbaf3s"), 16000);
  auto phones = labeler.label(audio, LabelSource::from_file(mini_align("bbaf3s")), "bbaf3s.mpg");
  expect_tidy(phones);
  auto dict = shared_dictionary();
  Segments words = read_grid_align(mini_align("bbaf3s"));
  for (const auto& p : phones) {
    if (p.phone == "SIL") continue;
    bool inside = false;
    for (const auto& w : words)
      inside |= w.label == p.word && p.start >= w.start - 1e-9 && p.end <= w.end + 1e-9;
    EXPECT_TRUE(inside) << p.phone << " of " << p.word << " at " << p.start;
  }
  auto spoken = words_and_phones(phones);
  ASSERT_EQ(spoken.size(), 6u);  // bin blue at f three soon
  for (const auto& [word, pron] : spoken) {
    auto v = dict->pronunciations(word);
    EXPECT_NE(std::find(v.begin(), v.end(), pron), v.end()) << word;
  }
  EXPECT_EQ(spoken[3].second, (Pronunciation{"EH", "F"}));  // the letter f, by its name
  EXPECT_EQ(speech_of(phones), (Pronunciation{"B", "IH", "N", "B", "L", "UW", "AE", "T", "EH", "F", "TH", "R",
                                              "IY", "S", "UW", "N"}));
}

TEST(PhoneAligner, TranscriptFindsTheWordsNearGridTimings) {
  Labeler labeler;
  Audio audio = decode_audio(test::mini_video("bbaf3s"), 16000);
  auto phones = labeler.label(audio, {LabelSource::Kind::transcript, "Bin blue at F three soon."}, "bbaf3s.mpg");
  expect_tidy(phones);
  auto spoken = words_and_phones(phones);
  ASSERT_EQ(spoken.size(), 6u);
  EXPECT_EQ(spoken[0].first, "bin");
  EXPECT_EQ(spoken[5].first, "soon");
  // GRID puts "bin" at 0.71-0.90 s; the unconstrained alignment must find it within 50 ms.
  EXPECT_NEAR(phones[1].start, 0.71, 0.05);
  EXPECT_EQ(phones[1].word, "bin");
}

TEST(PhoneRecognizer, RecognisesPhonesWithoutText) {
  RecognizerOptions o;
  o.context_independent = true;
  PhoneRecognizer r(o);
  auto phones = r.recognize(decode_audio(test::mini_video("bbaf3s"), 16000), "bbaf3s.mpg");
  expect_tidy(phones);
  EXPECT_EQ(phones.front().phone, "SIL");  // GRID sentences start in silence
  EXPECT_GE(speech_of(phones).size(), 8u);
  for (const auto& p : phones) {
    if (p.phone != "SIL") {
      EXPECT_EQ(p.word, "-");
    }
  }
}

TEST(PhoneAligner, BadInputsNameTheFileAndProblem) {
  Labeler labeler;
  Audio audio = decode_audio(test::mini_video("bbaf3s"), 16000);
  auto dir = test::temp_dir("align-bad");
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  };
  auto message = [&](const LabelSource& s, const Audio& a) {
    try {
      labeler.label(a, s, "media.mpg");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto unknown = write("unknown.align", "0 17750 sil\n17750 22500 blorptastic\n22500 30000 sil\n");
  EXPECT_NE(message(LabelSource::from_file(unknown), audio).find("unknown.align: word 'blorptastic'"),
            std::string::npos);
  auto late = write("late.align", "0 17750 sil\n17750 90000 bin\n");
  EXPECT_NE(message(LabelSource::from_file(late), audio).find("after the audio's end"), std::string::npos);
  Audio silent = audio;
  std::fill(silent.samples.begin(), silent.samples.end(), 0.0f);
  EXPECT_NE(message(LabelSource::from_file(mini_align("bbaf3s")), silent).find("silent"), std::string::npos);
  EXPECT_NE(message({LabelSource::Kind::transcript, "   "}, audio).find("empty transcript"), std::string::npos);
  EXPECT_NE(message({LabelSource::Kind::transcript, "zzyzx qwertyuiop"}, audio).find("zzyzx"), std::string::npos);
  auto lab = write("odd.lab", "0 1000000 sil\n1000000 2000000 xyz\n");
  EXPECT_NE(message(LabelSource::from_file(lab), audio).find("not an ARPAbet phone"), std::string::npos);
  EXPECT_THROW(LabelSource::from_file(dir / "words.txt"), InputError);
}

TEST(PhoneLabels, LabFileIsReadAsPhones) {
  auto dir = test::temp_dir("lab");
  write_htk_lab(dir / "x.lab", {{0.0, 0.5, "sil"}, {0.5, 0.6, "b"}, {0.6, 0.8, "ih1"}, {0.8, 1.0, "sp"}});
  auto phones = phones_from_label_file(dir / "x.lab");
  ASSERT_EQ(phones.size(), 4u);
  EXPECT_EQ(phones[1].phone, "B");
  EXPECT_EQ(phones[2].phone, "IH");
  EXPECT_EQ(phones[2].word, "-");
  EXPECT_EQ(phones[3].phone, "SIL");
}

namespace {

// The embedded sentences' audio one after another, their transcript, and GRID's word spans
// shifted to where each sentence lies in the whole.
struct LongSpeech {
  Audio audio;
  std::vector<std::string> words;
  Segments spans;
};

LongSpeech long_speech(double seconds) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(test::mini_corpus() / "video"))
    names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  LongSpeech s;
  for (std::size_t k = 0; s.audio.duration() < seconds; ++k) {
    const std::string& name = names[k % names.size()];
    const double offset = s.audio.duration();
    Audio a = decode_audio(test::mini_video(name), 16000);
    s.audio.samples.insert(s.audio.samples.end(), a.samples.begin(), a.samples.end());
    for (auto w : read_grid_align(mini_align(name))) {
      if (w.label == "sil" || w.label == "sp") continue;
      s.words.push_back(w.label);
      w.start += offset;
      w.end += offset;
      s.spans.push_back(w);
    }
  }
  return s;
}

// The phone of each 10 ms frame.
std::vector<std::string> phone_per_frame(const PhoneAlignment& a, double seconds) {
  std::vector<std::string> out(static_cast<std::size_t>(seconds * 100), "SIL");
  for (const auto& p : a)
    for (auto t = static_cast<std::size_t>(p.start * 100); t < out.size() && t < p.end * 100; ++t) out[t] = p.phone;
  return out;
}

}  // namespace

// a long transcript is aligned in windows (linear time); the windows must
// find the same words where one pass over the whole does, and near GRID's own timings.
TEST(PhoneAligner, LongTranscriptIsAlignedInWindowsLikeInOnePass) {
  const LongSpeech speech = long_speech(45);
  PhoneAligner one_pass(shared_dictionary(), AlignerOptions{{}, 5, 1000.0});
  PhoneAligner windowed(shared_dictionary(), AlignerOptions{{}, 5, 0.0});  // 10 s windows from the start
  const auto whole = one_pass.align_transcript(speech.audio, speech.words, "long.wav");
  const auto parts = windowed.align_transcript(speech.audio, speech.words, "long.wav");
  expect_tidy(parts);
  // Every word, in order.
  const auto spoken = words_and_phones(parts);
  ASSERT_EQ(spoken.size(), speech.words.size());
  for (std::size_t i = 0; i < spoken.size(); ++i) EXPECT_EQ(spoken[i].first, speech.words[i]) << i;
  // The same phone in nearly every frame as one pass.
  const auto a = phone_per_frame(whole, speech.audio.duration());
  const auto b = phone_per_frame(parts, speech.audio.duration());
  std::size_t same = 0;
  for (std::size_t t = 0; t < a.size(); ++t) same += a[t] == b[t];
  EXPECT_GT(static_cast<double>(same) / a.size(), 0.97) << same << " of " << a.size() << " frames";
  // Each word's middle inside GRID's span of it (50 ms tolerance), for all but a few.
  std::size_t inside = 0, word = 0;
  std::vector<std::pair<double, double>> found;  // each spoken word's first and last time
  for (const auto& p : parts) {
    if (p.phone == "SIL") continue;
    if (found.size() == word) found.push_back({p.start, p.end});
    found.back().second = p.end;
    if (&p == &parts.back() || (&p)[1].phone == "SIL" || (&p)[1].word != p.word) ++word;
  }
  ASSERT_EQ(found.size(), speech.spans.size());
  for (std::size_t i = 0; i < found.size(); ++i) {
    const double mid = 0.5 * (found[i].first + found[i].second);
    inside += mid > speech.spans[i].start - 0.05 && mid < speech.spans[i].end + 0.05;
  }
  EXPECT_GE(static_cast<double>(inside) / found.size(), 0.95) << inside << " of " << found.size() << " words";
  std::cerr << speech.audio.duration() << " s: " << same << " of " << a.size() << " frames as one pass, " << inside
            << " of " << found.size() << " words inside GRID's spans\n";
}

// phone recognition of a long line runs in 30 s windows cut at quiet frames
// (bounded memory); the windows must recognise what one pass over the whole does, bar the
// frames near a cut, and cover the line without gaps.
TEST(PhoneRecognizer, LongSpeechIsRecognisedInWindowsLikeInOnePass) {
  const LongSpeech speech = long_speech(75);
  RecognizerOptions once, windows;
  once.single_pass_seconds = 1000;
  windows.single_pass_seconds = 0;  // windows from the start
  const auto whole = PhoneRecognizer(once).recognize(speech.audio, "long.wav");
  const auto parts = PhoneRecognizer(windows).recognize(speech.audio, "long.wav");
  expect_tidy(parts);
  ASSERT_FALSE(parts.empty());
  EXPECT_NEAR(parts.back().end, speech.audio.duration(), 0.05);
  const auto a = phone_per_frame(whole, speech.audio.duration());
  const auto b = phone_per_frame(parts, speech.audio.duration());
  std::size_t same = 0;
  for (std::size_t t = 0; t < a.size(); ++t) same += a[t] == b[t];
  EXPECT_GT(static_cast<double>(same) / a.size(), 0.95) << same << " of " << a.size() << " frames";
  std::cerr << speech.audio.duration() << " s: " << same << " of " << a.size() << " frames as one pass\n";
  // A line shorter than single_pass_seconds is recognised in one pass, as before.
  RecognizerOptions short_line;
  const Audio one = decode_audio(test::mini_video("bbaf3s"), 16000);
  const auto by_default = PhoneRecognizer(short_line).recognize(one, "one.wav");
  const auto in_one = PhoneRecognizer(once).recognize(one, "one.wav");
  ASSERT_EQ(by_default.size(), in_one.size());
  for (std::size_t i = 0; i < in_one.size(); ++i) {
    EXPECT_EQ(by_default[i].phone, in_one[i].phone) << i;
    EXPECT_EQ(by_default[i].start, in_one[i].start) << i;
    EXPECT_EQ(by_default[i].end, in_one[i].end) << i;
  }
}

// Audio cut inside its transcript's last word keeps the words that fit (and counts the rest
// as left out); a transcript that does not match the audio is still an error.
TEST(PhoneAligner, AudioCutShortKeepsTheWordsThatFit) {
  LongSpeech speech = long_speech(12);
  // Cut the sound 30 ms into the last word: too short for its phones (a word squeezed into
  // half its time still aligns, and is kept).
  const Segment& last = speech.spans.back();
  const double cut = last.start + 0.03;
  speech.audio.samples.resize(static_cast<std::size_t>(cut * speech.audio.sample_rate));
  PhoneAligner aligner(shared_dictionary(), AlignerOptions{{}, 5, 0.0});
  const auto a = aligner.align_transcript(speech.audio, speech.words, "cut.wav");
  expect_tidy(a);
  EXPECT_GE(aligner.stats().left_out, 1u);
  const auto spoken = words_and_phones(a);
  ASSERT_GE(spoken.size() + 2, speech.words.size());
  ASSERT_LT(spoken.size(), speech.words.size());
  for (std::size_t i = 0; i < spoken.size(); ++i) EXPECT_EQ(spoken[i].first, speech.words[i]) << i;

  // Words of other sentences over this audio: no fit, an error naming the file.
  std::vector<std::string> other(speech.words.size(), "zero");
  PhoneAligner strict(shared_dictionary(), AlignerOptions{{}, 5, 0.0});
  EXPECT_THROW(
      {
        try {
          strict.align_transcript(speech.audio, other, "wrong.wav");
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("wrong.wav"), std::string::npos);
          throw;
        }
      },
      InputError);
}

// A stretch of transcript that is not what was said (words of another text in place of six
// spoken ones) is labelled as unmatched speech where it lies; the right transcript has none.
// The alignment may not find its way back after it (the words after it are then unmatched or
// left out at the end), but what it labels as words is right: before the stretch the phones
// are those of the right transcript, and after it nearly every frame whose phone differs is
// labelled unmatched or left out. Before, such a take failed whole or was aligned silently.
TEST(PhoneAligner, AStretchOfWrongTranscriptIsLabelledUnmatched) {
  const LongSpeech speech = long_speech(45);
  const std::size_t first = speech.words.size() / 2, count = 6;
  std::vector<std::string> wrong = speech.words;
  const std::vector<std::string> other{"however", "the", "committee", "finally", "decided", "against"};
  std::copy(other.begin(), other.end(), wrong.begin() + static_cast<std::ptrdiff_t>(first));

  PhoneAligner right_aligner(shared_dictionary(), AlignerOptions{{}, 5, 0.0});
  const auto right = right_aligner.align_transcript(speech.audio, speech.words, "right.wav");
  EXPECT_EQ(right_aligner.stats().unmatched, 0u);
  for (const auto& p : right) EXPECT_NE(p.word, kUnmatchedWord) << p.start;

  PhoneAligner aligner(shared_dictionary(), AlignerOptions{{}, 5, 0.0});
  const auto a = aligner.align_transcript(speech.audio, wrong, "wrong.wav");
  expect_tidy(a);
  EXPECT_GT(aligner.stats().unmatched, 0u);
  const double from = speech.spans[first].start, to = speech.spans[first + count - 1].end;
  double unmatched_inside = 0, first_unmatched = 1e9;
  for (const auto& p : a)
    if (p.word == kUnmatchedWord) {
      unmatched_inside += std::max(0.0, std::min(p.end, to) - std::max(p.start, from));
      first_unmatched = std::min(first_unmatched, p.start);
    }
  EXPECT_GT(unmatched_inside, 0.5 * (to - from)) << "of " << to - from << " s";
  EXPECT_GT(first_unmatched, from - 3.0);  // it starts near the wrong words
  // Frame by frame against the right transcript's alignment.
  const double seconds = speech.audio.duration();
  const auto r = phone_per_frame(right, seconds);
  const auto w = phone_per_frame(a, seconds);
  std::vector<bool> flagged(r.size(), false);
  double aligned_end = 0;  // where the last word it aligned ends: after it, words were left out
  for (const auto& p : a) {
    if (p.phone != "SIL") aligned_end = p.end;
    if (p.word != kUnmatchedWord) continue;
    for (auto t = static_cast<std::size_t>(p.start * 100); t < flagged.size() && t < p.end * 100; ++t) flagged[t] = true;
  }
  std::size_t before = 0, before_same = 0, after = 0, after_wrong = 0;
  for (std::size_t t = 0; t < r.size(); ++t) {
    const double at = t / 100.0;
    if (at < from - 3.0) {
      ++before;
      before_same += r[t] == w[t];
    } else if (at > to && at < aligned_end) {
      ++after;
      after_wrong += r[t] != w[t] && !flagged[t];
    }
  }
  EXPECT_GT(static_cast<double>(before_same) / before, 0.97) << before_same << " of " << before << " frames";
  EXPECT_LT(static_cast<double>(after_wrong) / std::max<std::size_t>(after, 1), 0.1)
      << after_wrong << " of " << after << " frames after the stretch differ unflagged";
  std::cerr << "unmatched " << aligner.stats().unmatched << " words, left out " << aligner.stats().left_out
            << "; after the stretch " << after_wrong << " of " << after << " frames differ unflagged\n";
}

// A voice 7 semitones higher, formants 3 (s1's sentences through Rubber Band), aligned from its
// transcript with the frequency warp 1.24: the warp reaches the decoder (the phones move), the
// alignment stays whole and tidy, and GRID's word frames get their word at least as often as
// without (on s1's 22 validation sentences so re-voiced, 0.678 of them without and 0.738 with:
// docs/methods.md; these sentences align well either way).
TEST(PhoneAligner, AHigherVoiceIsAlignedWithTheFrequencyWarp) {
  EXPECT_THROW(PhoneAligner(shared_dictionary(), AlignerOptions{.frequency_warp = 0.4}), std::invalid_argument);
  LabelerOptions warped;
  warped.aligner.frequency_warp = 1.24;
  Labeler plain_labeler, warped_labeler(warped);
  std::size_t frames = 0, plain_right = 0, warped_right = 0, moved = 0;
  for (const std::string name : {"bbaf3s", "bgia5a", "lgbs7s", "pgik1a", "prii9a", "sban3s"}) {
    SCOPED_TRACE(name);
    const Audio higher = shift_voice(decode_audio(test::mini_video(name), 16000), VoiceShift::parse("7:3"));
    const Segments words = read_grid_align(mini_align(name));
    std::string transcript;
    for (const auto& w : words)
      if (!is_silence_word(w.label)) transcript += w.label + " ";
    const LabelSource source{LabelSource::Kind::transcript, transcript};
    const auto plain = plain_labeler.label(higher, source, name), read_warped = warped_labeler.label(higher, source, name);
    expect_tidy(read_warped);
    EXPECT_EQ(speech_of(read_warped).size(), speech_of(plain).size());  // every word, one pronunciation each
    for (std::size_t i = 0; i < std::min(plain.size(), read_warped.size()); ++i)
      moved += std::abs(plain[i].start - read_warped[i].start) > 1e-9;
    const auto plain_frames = frame_labels(plain, 75), warped_frames = frame_labels(read_warped, 75);
    for (const auto& w : words) {
      if (is_silence_word(w.label)) continue;
      for (auto k = static_cast<std::size_t>(std::lround(w.start * 25)); k < std::min<std::size_t>(75, std::lround(w.end * 25)); ++k) {
        ++frames;
        plain_right += plain_frames[k].word == w.label;
        warped_right += warped_frames[k].word == w.label;
      }
    }
  }
  EXPECT_GT(moved, 0u);
  ASSERT_GT(frames, 150u);
  EXPECT_GE(warped_right, plain_right) << plain_right << " and " << warped_right << " of " << frames;
}
