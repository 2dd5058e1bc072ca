#include <gtest/gtest.h>

#include <fstream>

#include "core/error.hpp"
#include "corpus/corpus.hpp"
#include "corpus/labels.hpp"
#include "test_paths.hpp"

using namespace talkhead;

namespace {
std::filesystem::path write(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name, std::ios::binary) << text;
  return dir / name;
}
}  // namespace

TEST(GridAlign, RealFileReadsInSeconds) {
  auto segs = read_grid_align(test::mini_corpus() / "align/bbaf3s.align");
  ASSERT_EQ(segs.size(), 8u);
  EXPECT_EQ(segs[0].label, "sil");
  EXPECT_DOUBLE_EQ(segs[1].start, 17750 / 25000.0);
  EXPECT_EQ(segs[1].label, "bin");
  EXPECT_DOUBLE_EQ(segs.back().end, 74500 / 25000.0);
}

TEST(HtkLab, ReadsHundredNanosecondUnitsAndRoundTrips) {
  auto dir = test::temp_dir("corpus");
  auto p = write(dir, "a.lab", "0 1000000 sil\n1000000 2500000 b -12.5\n2500000 4000000 ih\n");
  auto segs = read_htk_lab(p);
  ASSERT_EQ(segs.size(), 3u);
  EXPECT_DOUBLE_EQ(segs[1].start, 0.1);
  EXPECT_DOUBLE_EQ(segs[2].end, 0.4);
  EXPECT_EQ(segs[1].label, "b");
  write_htk_lab(dir / "b.lab", segs);
  auto again = read_htk_lab(dir / "b.lab");
  ASSERT_EQ(again.size(), 3u);
  EXPECT_NEAR(again[2].end, 0.4, 1e-9);
}

const char* kLongTextGrid = R"(File type = "ooTextFile"
Object class = "TextGrid"

xmin = 0
xmax = 1.0
tiers? <exists>
size = 2
item []:
    item [1]:
        class = "IntervalTier"
        name = "words"
        xmin = 0
        xmax = 1.0
        intervals: size = 2
        intervals [1]:
            xmin = 0
            xmax = 0.4
            text = ""
        intervals [2]:
            xmin = 0.4
            xmax = 1.0
            text = "say ""hi"""
    item [2]:
        class = "IntervalTier"
        name = "phones"
        xmin = 0
        xmax = 1.0
        intervals: size = 3
        intervals [1]:
            xmin = 0
            xmax = 0.4
            text = "sil"
        intervals [2]:
            xmin = 0.4
            xmax = 0.7
            text = "HH"
        intervals [3]:
            xmin = 0.7
            xmax = 1.0
            text = "AY1"
)";

const char* kShortTextGrid = R"("ooTextFile"
"TextGrid"
0
1.0
<exists>
2
"TextTier"
"marks"
0
1.0
1
0.5
"m"
"IntervalTier"
"phones"
0
1.0
2
0
0.5
"sil"
0.5
1.0
"AA1"
)";

TEST(TextGrid, LongFormatWithQuotesAndTwoTiers) {
  auto dir = test::temp_dir("corpus");
  TextGrid g = read_textgrid(write(dir, "a.TextGrid", kLongTextGrid));
  ASSERT_EQ(g.tiers.size(), 2u);
  EXPECT_EQ(g.tiers[0].intervals[1].label, "say \"hi\"");
  const auto* phones = g.tier("PHONES");
  ASSERT_NE(phones, nullptr);
  ASSERT_EQ(phones->intervals.size(), 3u);
  EXPECT_EQ(phones->intervals[2].label, "AY1");
  EXPECT_DOUBLE_EQ(phones->intervals[1].start, 0.4);
}

TEST(TextGrid, ShortFormatSkipsPointTiers) {
  auto dir = test::temp_dir("corpus");
  TextGrid g = read_textgrid(write(dir, "b.TextGrid", kShortTextGrid));
  ASSERT_EQ(g.tiers.size(), 1u);
  EXPECT_EQ(g.tiers[0].name, "phones");
  EXPECT_EQ(g.tiers[0].intervals[1].label, "AA1");
}

TEST(TextGrid, TruncatedAndWrongFilesAreErrors) {
  auto dir = test::temp_dir("corpus");
  std::string text = kLongTextGrid;
  for (std::size_t cut : {10ul, 100ul, 300ul, text.size() - 20}) {
    auto p = write(dir, "cut.TextGrid", text.substr(0, cut));
    EXPECT_THROW(read_textgrid(p), InputError) << "cut at " << cut;
  }
  EXPECT_THROW(read_textgrid(write(dir, "x.TextGrid", "0 1 sil\n")), InputError);
  EXPECT_THROW(read_textgrid(write(dir, "e.TextGrid", "")), InputError);
}

TEST(Transcript, WordsAreLowerCasedWithoutPunctuation) {
  auto dir = test::temp_dir("corpus");
  auto words = read_transcript(write(dir, "t.txt", "Bin BLUE at F two, now!\n"));
  EXPECT_EQ(words, (std::vector<std::string>{"bin", "blue", "at", "f", "two", "now"}));
  EXPECT_THROW(read_transcript(write(dir, "p.txt", "... !!\n")), InputError);
}

TEST(LabelsPerFrame, MajorityOverlapAtBoundaries) {
  // frame 0 = [0, .04): a 0.00-0.015, b 0.015-0.05 -> b covers more
  Segments segs = {{0.0, 0.015, "a"}, {0.015, 0.05, "b"}, {0.05, 0.12, "c"}};
  auto f = labels_per_frame(segs, 4, 25.0, "SIL");
  EXPECT_EQ(f, (std::vector<std::string>{"b", "c", "c", "SIL"}));
  // exact tie goes to the earlier segment
  Segments tie = {{0.0, 0.02, "x"}, {0.02, 0.04, "y"}};
  EXPECT_EQ(labels_per_frame(tie, 1, 25.0, "SIL")[0], "x");
}

class BadLabels : public ::testing::TestWithParam<std::pair<std::string, std::string>> {};

TEST_P(BadLabels, AlignFileIsOneLineErrorNamingTheFile) {
  auto dir = test::temp_dir("corpus");
  auto p = write(dir, "bad.align", GetParam().first);
  try {
    read_grid_align(p);
    FAIL() << GetParam().second;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), p.string());
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadLabels,
    ::testing::Values(std::make_pair(std::string(""), std::string("empty")), std::make_pair(std::string("   \n\n"), std::string("blank")),
                      std::make_pair(std::string("0 100\n"), std::string("missing label")), std::make_pair(std::string("0 abc sil\n"), std::string("non-numeric")),
                      std::make_pair(std::string("-5 100 sil\n"), std::string("negative")), std::make_pair(std::string("100 50 sil\n"), std::string("end before start")),
                      std::make_pair(std::string("0 100 a\n50 200 b\n"), std::string("overlap")), std::make_pair(std::string("0 nan sil\n"), std::string("NaN")),
                      std::make_pair(std::string("0 inf sil\n"), std::string("infinity")), std::make_pair(std::string("0 1e300 sil\n"), std::string("huge")),
                      std::make_pair(std::string("0 100 \xff\xfe\n"), std::string("non-UTF-8")),
                      std::make_pair(std::string("0 1\0 2", 6), std::string("binary"))));

TEST(Corpus, MiniCorpusHas50SentencesWithAlignments) {
  Corpus c = scan_corpus(test::mini_corpus());
  ASSERT_EQ(c.sentences.size(), 50u);
  for (auto& s : c.sentences) EXPECT_TRUE(s.align.has_value()) << s.name;
  EXPECT_NE(c.find("bbaf3s"), nullptr);
  EXPECT_EQ(c.find("nope"), nullptr);
  auto train = read_split(test::mini_corpus() / "splits/train.txt", c);
  EXPECT_EQ(train.size(), 40u);
}

TEST(Corpus, SplitErrorsNameTheSplitFile) {
  Corpus c = scan_corpus(test::mini_corpus());
  auto dir = test::temp_dir("corpus");
  for (const char* text : {"bbaf3s\nnot_a_sentence\n", "bbaf3s\nbbaf3s\n", "", "# only a comment\n"}) {
    auto p = write(dir, "split.txt", text);
    try {
      read_split(p, c);
      FAIL() << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), p.string());
    }
  }
}

TEST(Corpus, NotADirectoryOrNoMediaIsError) {
  auto dir = test::temp_dir("corpus");
  EXPECT_THROW(scan_corpus(dir / "missing"), InputError);
  EXPECT_THROW(scan_corpus(dir), InputError);
  write(dir, "f.txt", "x");
  EXPECT_THROW(scan_corpus(dir / "f.txt"), InputError);
}

// A label file of a few bytes that claims days of labels is refused when it is read, before
// anything is made per frame; one that ends within the 4-hour bound is read.
TEST(Labels, TimesBeyondTheLongestInputAreRefusedWhenRead) {
  auto dir = test::temp_dir("corpus");
  const auto days = dir / "days.align";
  std::ofstream(days) << "0 24999999999 sil\n";  // 19 bytes: 999 999.99996 s, 25 M frames of tokens before
  ASSERT_LT(std::filesystem::file_size(days), 21u);
  try {
    read_grid_align(days);
    FAIL() << "read days of labels";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("days.align"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("4 hours"), std::string::npos) << e.what();
  }
  const auto lab = dir / "days.lab";
  std::ofstream(lab) << "0 144000000001 sil\n";  // 14 400.0000001 s in 100 ns units: just past
  EXPECT_THROW(read_htk_lab(lab), InputError);
  const auto ok = dir / "hour.align";
  std::ofstream(ok) << "0 90000000 sil\n";  // exactly an hour
  const Segments hour = read_grid_align(ok);
  ASSERT_EQ(hour.size(), 1u);
  EXPECT_EQ(hour[0].end, 3600.0);
  const auto grid = dir / "days.TextGrid";
  std::ofstream(grid) << "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\nxmin = 0\nxmax = 1e6\n"
                         "tiers? <exists>\nsize = 1\nitem []:\n    item [1]:\n        class = \"IntervalTier\"\n"
                         "        name = \"phones\"\n        xmin = 0\n        xmax = 1e6\n"
                         "        intervals: size = 1\n        intervals [1]:\n            xmin = 0\n"
                         "            xmax = 1e6\n            text = \"sil\"\n";
  EXPECT_THROW(read_textgrid(grid), InputError);
}
