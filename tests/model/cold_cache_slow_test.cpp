// The cold path is as deterministic as the warm one: labels, features and fits
// computed into empty caches do not depend on the thread count, the order of the sentences,
// or what the process computed before; a model trained from empty caches equals one trained
// from a warm cache byte for byte.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <map>

#include "cli_runner.hpp"
#include "model/talking_head.hpp"
#include "test_paths.hpp"

using namespace talkhead;

namespace {

// Every file of a cache directory: name -> bytes.
std::map<std::string, std::string> cache_files(const std::filesystem::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[std::filesystem::relative(e.path(), dir).string()] = test::slurp(e.path());
  return out;
}

// Prepares `sentences` into a new empty cache with `threads` threads.
std::map<std::string, std::string> cold_prepare(const std::vector<SentenceFiles>& sentences, int threads,
                                                const std::string& tag) {
  const auto dir = test::temp_dir(tag);
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  prepare(sentences, {}, Cache(dir), false);
  omp_set_num_threads(before);
  return cache_files(dir);
}

void expect_same_entries(const std::map<std::string, std::string>& a, const std::map<std::string, std::string>& b,
                         const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  std::size_t differ = 0;
  for (const auto& [name, bytes] : a) {
    auto it = b.find(name);
    if (it == b.end() || it->second != bytes) ++differ;
  }
  EXPECT_EQ(differ, 0u) << what << ": entries that differ";
}

// A model trained with the default settings, features, labels and fits through `cache`.
std::string model_bytes(const std::vector<SentenceFiles>& train, const Cache& cache, const std::filesystem::path& out) {
  auto data = prepare(train, {}, cache, false).sentences;
  std::vector<std::filesystem::path> media;
  for (const auto& s : train) media.push_back(s.media);
  TalkingHeadModel::train(data, media, {}, cache).save(out);
  return test::slurp(out);
}

}  // namespace

TEST(ColdCache, PrepareIsIndependentOfThreadsAndOrder) {
  Corpus c = scan_corpus(test::mini_corpus());
  std::vector<SentenceFiles> all(c.sentences.begin(), c.sentences.begin() + 16);
  auto reversed = all;
  std::reverse(reversed.begin(), reversed.end());
  auto one = cold_prepare(all, 1, "cold1");
  ASSERT_EQ(one.size(), all.size());
  expect_same_entries(one, cold_prepare(all, 2, "cold2"), "1 vs 2 threads");
  expect_same_entries(one, cold_prepare(reversed, 2, "cold2r"), "forward vs reversed order");
}

TEST(ColdCache, LabelCommandGivesTheCorpusPathsLabels) {
  Corpus c = scan_corpus(test::mini_corpus());
  std::vector<SentenceFiles> some(c.sentences.begin(), c.sentences.begin() + 6);
  auto data = prepare(some, {}, Cache(), false).sentences;  // one thread's Labeler for several
  for (std::size_t i = 0; i < some.size(); ++i) {
    auto r = test::run_talkhead("label " + test::quote(some[i].media.string()) + " --align " +
                                test::quote(some[i].align->string()) + " --frames");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::string expected;
    for (std::size_t k = 0; k < data[i].labels.size(); ++k)
      expected += std::to_string(k) + "\t" + data[i].labels[k].phone + "\t" + data[i].labels[k].word + "\n";
    EXPECT_EQ(r.out, expected) << some[i].name;
  }
}

TEST(ColdCache, ModelFromEmptyCachesEqualsModelFromAWarmCache) {
  Corpus c = scan_corpus(test::mini_corpus());
  auto train = read_split(test::mini_corpus() / "splits/train.txt", c);  // all 40, as `make demo`
  const auto dir = test::temp_dir("coldmodel");
  // Two empty caches agreeing is PrepareIsIndependentOfThreadsAndOrder's part (the cold
  // entries are the same bytes); here the model trained while filling a cache equals the one
  // trained from what it holds.
  const Cache a(dir / "a");
  const std::string cold = model_bytes(train, a, dir / "cold.thm");
  const std::string warm = model_bytes(train, a, dir / "warm.thm");
  ASSERT_FALSE(cold.empty());
  EXPECT_TRUE(cold == warm) << "empty and warm cache gave different model files";
}

// The 250 training sentences of the shared corpus (14 differed before the cold path was made deterministic).
TEST(ColdCache, FullTrainingSplitPreparesIdenticallyWithOneAndTwoThreads) {
  const auto shared = test::shared_corpus();
  if (!std::filesystem::exists(shared / "splits/train.txt")) GTEST_SKIP() << "no shared corpus";
  Corpus c = scan_corpus(shared);
  auto train = read_split(shared / "splits/train.txt", c);
  auto one = cold_prepare(train, 1, "full1");
  ASSERT_EQ(one.size(), train.size());
  expect_same_entries(one, cold_prepare(train, 2, "full2"), "1 vs 2 threads, 250 sentences");
}
