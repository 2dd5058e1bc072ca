// Work cut into shards for batch schedulers (--shard I/N on prepare, synth --batch, cues
// --batch and eval) gives, put together, what one run gives: eval --merge the same table.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "cli_runner.hpp"
#include "test_paths.hpp"
#include "trained_cli_model.hpp"

namespace talkhead::test {
namespace {

// The slow CLI tests' small model (trained_cli_model.hpp).
const std::filesystem::path& tiny_model() { return trained().model; }

nlohmann::json json_of(const RunResult& r) {
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

// Everything but the seconds, which no two runs share.
nlohmann::json without_times(nlohmann::json j) {
  for (auto& m : j["methods"]) {
    m.erase("synthesis_s_per_sentence");
    for (auto& s : m["per_sentence"]) s.erase("seconds");
  }
  j.erase("corpus");
  j.erase("split");
  j.erase("shard");
  return j;
}

TEST(CliShards, EvalShardsMergeIntoExactlyTheTableOfOneRun) {
  const auto dir = temp_dir("shard-eval");
  const std::string base = "-q eval --model " + quote(tiny_model().string()) + " " + quote(mini_corpus().string()) +
                           " --split " + quote((mini_corpus() / "splits/test.txt").string()) +
                           " --methods dnn-window,phone-regression --cache " + quote((dir / "cache").string());
  const auto whole = json_of(run_talkhead(base + " --json"));
  ASSERT_EQ(whole["sentences"], 10);
  std::string files;
  std::size_t sentences = 0;
  for (int i = 0; i < 3; ++i) {
    const auto r = run_talkhead(base + " --json --shard " + std::to_string(i) + "/3");
    const auto j = json_of(r);
    EXPECT_EQ(j["shard"], std::to_string(i) + "/3");
    sentences += j["sentences"].get<std::size_t>();
    const auto f = dir / ("shard" + std::to_string(i) + ".json");
    put(f, r.out);
    files += " " + quote(f.string());
  }
  EXPECT_EQ(sentences, 10u);
  const auto merged = json_of(run_talkhead("eval --merge" + files + " --json"));
  EXPECT_EQ(without_times(merged), without_times(whole));
  // The printed table too, bit for bit.
  const auto table = run_talkhead(base);
  const auto merged_table = run_talkhead("eval --merge" + files);
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_EQ(merged_table.out, table.out);
  // A shard twice, or a file of something else, is refused naming the file.
  const auto twice = run_talkhead("eval --merge" + files + " " + quote((dir / "shard0.json").string()));
  EXPECT_EQ(twice.exit_code, 1);
  EXPECT_NE(twice.err.find("shard0.json"), std::string::npos) << twice.err;
  put(dir / "other.json", R"({"sentences": 3, "labels": "aligned", "methods": [{"name": "dnn-window"}]})");
  const auto other = run_talkhead("eval --merge " + quote((dir / "other.json").string()));
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_NE(other.err.find("other.json"), std::string::npos) << other.err;
  EXPECT_EQ(run_talkhead("eval --merge" + files + " --shard 0/2").exit_code, 2);
  // A shard missing (a failed job) is not a smaller table but an error.
  const auto missing = run_talkhead("eval --merge " + quote((dir / "shard0.json").string()) + " " +
                                    quote((dir / "shard2.json").string()));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("1/3"), std::string::npos) << missing.err;
}

std::string batch_list(const std::filesystem::path& dir) {
  std::string list;
  for (const std::string name : {"bbaf3s", "bbal6n", "bbal8p", "bbaz4n", "bbaz5s", "bgia5a"})
    list += mini_video(name).string() + "\n";  // labels: the .align beside? no: recognition
  put(dir / "lines.txt", list);
  return (dir / "lines.txt").string();
}

TEST(CliShards, BatchShardsTogetherAreTheWholeBatch) {
  const auto dir = temp_dir("shard-batch");
  const std::string list = batch_list(dir);
  std::set<std::string> names;
  for (int i = 0; i < 2; ++i) {
    const auto j = json_of(run_talkhead("-q cues --batch " + quote(list) + " --shard " + std::to_string(i) +
                                        "/2 -o " + quote((dir / "cues").string())));
    EXPECT_EQ(j["failed"], 0);
    // A partition, not one shard taking everything: 6 names hashed into 2 shards.
    EXPECT_GT(j["lines"].size(), 0u) << "shard " << i << "/2 holds no line";
    EXPECT_LT(j["lines"].size(), 6u) << "shard " << i << "/2 holds every line";
    for (const auto& l : j["lines"]) EXPECT_TRUE(names.insert(l["name"].get<std::string>()).second);
  }
  EXPECT_EQ(names.size(), 6u);
  // Each file is what `talkhead cues` writes for that line alone.
  const auto one = run_talkhead("-q cues " + quote(mini_video("bbal6n").string()));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_EQ(slurp(dir / "cues/bbal6n.tsv"), one.out);
  std::set<std::string> synthesised;
  for (int i = 0; i < 3; ++i) {
    const auto j = json_of(run_talkhead("-q synth --model " + quote(tiny_model().string()) + " --batch " +
                                        quote(list) + " --shard " + std::to_string(i) + "/3 -o " +
                                        quote((dir / "synth").string())));
    for (const auto& l : j["lines"]) EXPECT_TRUE(synthesised.insert(l["name"].get<std::string>()).second);
  }
  EXPECT_EQ(synthesised, names);
  for (const auto& n : names) EXPECT_TRUE(std::filesystem::exists(dir / "synth" / n / "video.mp4")) << n;
  EXPECT_EQ(run_talkhead("synth --model " + quote(tiny_model().string()) + " " + quote(mini_video("bbal6n").string()) +
                         " --shard 0/2 -o " + quote((dir / "x").string()))
                .exit_code,
            2);
}

}  // namespace
}  // namespace talkhead::test
