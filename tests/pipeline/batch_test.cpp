// Batch lists: parsing with known answers, and lines that fail while the others go on.
#include "pipeline/batch.hpp"

#include <gtest/gtest.h>

#include <atomic>

#include "core/error.hpp"
#include "cli_runner.hpp"
#include "test_paths.hpp"

using namespace talkhead;

TEST(Batch, ReadsLinesTranscriptsAndLabelFilesBesideTheMedia) {
  const auto dir = test::temp_dir("batch");
  test::put(dir / "b.lab", "0 10000000 sil\n");
  test::put(dir / "list.tsv",
            "# lines of dialogue\n"
            "a.wav\tbin blue at f two now\n"
            "\n"
            "b.wav\n"
            "sub/c.mpg\t\n" +
                (dir / "abs.wav").string() + "\tplace red\r\n");
  const auto lines = read_batch(dir / "list.tsv");
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0].media, dir / "a.wav");
  EXPECT_EQ(lines[0].name, "a");
  EXPECT_EQ(lines[0].labels.kind, LabelSource::Kind::transcript);
  EXPECT_EQ(lines[0].labels.value, "bin blue at f two now");
  EXPECT_EQ(lines[1].labels.kind, LabelSource::Kind::lab);  // b.lab beside b.wav
  EXPECT_EQ(lines[2].media, dir / "sub" / "c.mpg");
  EXPECT_EQ(lines[2].labels.kind, LabelSource::Kind::recognize);
  EXPECT_EQ(lines[3].media, dir / "abs.wav");
  EXPECT_EQ(lines[3].labels.value, "place red");
}

TEST(Batch, BadListsNameTheFileAndLine) {
  const auto dir = test::temp_dir("batch-bad");
  auto problem = [&](const std::string& text) {
    test::put(dir / "l.tsv", text);
    try {
      read_batch(dir / "l.tsv");
    } catch (const InputError& e) {
      EXPECT_NE(e.file().find("l.tsv"), std::string::npos);
      return e.problem();
    }
    return std::string("no error");
  };
  EXPECT_EQ(problem("# only a comment\n\n"), "no lines");
  EXPECT_NE(problem("a.wav\n\tbin blue\n").find("line 2"), std::string::npos);
  EXPECT_NE(problem("x/a.wav\ny/a.mpg\n").find("'a'"), std::string::npos);
  EXPECT_THROW(read_batch(dir / "missing.tsv"), InputError);
}

TEST(Batch, AFailedLineIsReportedAndTheOthersRun) {
  std::vector<BatchLine> lines(5);
  for (std::size_t i = 0; i < lines.size(); ++i) lines[i].name = std::to_string(i);
  std::atomic<int> ran{0};
  const auto errors = run_batch(lines, [&](const BatchLine& l) {
    ++ran;
    if (l.name == "1" || l.name == "3") throw InputError(l.name + ".wav", "no such file");
  });
  EXPECT_EQ(ran.load(), 5);
  ASSERT_EQ(errors.size(), 5u);
  EXPECT_EQ(errors[1], "1.wav: no such file");
  EXPECT_EQ(errors[3], "3.wav: no such file");
  EXPECT_TRUE(errors[0].empty() && errors[2].empty() && errors[4].empty());
  // Anything but bad input stops the batch.
  EXPECT_THROW(run_batch(lines, [](const BatchLine&) { throw std::logic_error("bug"); }), std::logic_error);
}
