// An interrupted run (SIGINT, SIGTERM) must leave no partial output and a valid cache.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>
#include <vector>

#include "cli_runner.hpp"
#include "test_paths.hpp"

extern char** environ;

using namespace talkhead::test;

namespace {

pid_t spawn_talkhead(const std::vector<std::string>& args) {
  std::vector<std::string> argv_s = {TALKHEAD_BIN, "-q"};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  // Default dispositions, as for a user at a terminal: a non-interactive CI shell starts
  // background jobs with SIGINT ignored, and talkhead leaves ignored signals ignored.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults;
  sigemptyset(&defaults);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&defaults, sig);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &actions, &attr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  return pid;
}

std::vector<std::string> temporaries_under(const std::filesystem::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) found.push_back(e.path().string());
  return found;
}

}  // namespace

// Training runs the whole pipeline (features, labels, AAM fits into the cache, then the model
// file), so stopping it at several moments exercises every writer that a long run has open.
TEST(CliInterrupt, StoppedTrainingLeavesNoPartialFilesAndAValidCache) {
  auto dir = temp_dir("cli-interrupt");
  const auto cache = dir / "cache";
  const std::string split = (mini_corpus() / "splits/train.txt").string();
  struct Stop {
    int signal;
    int after_ms;
  };
  for (Stop stop : {Stop{SIGINT, 300}, Stop{SIGTERM, 1500}, Stop{SIGINT, 4000}, Stop{SIGTERM, 8000}}) {
    SCOPED_TRACE("signal " + std::to_string(stop.signal) + " after " + std::to_string(stop.after_ms) + " ms");
    const auto out = dir / ("out" + std::to_string(stop.after_ms));
    std::filesystem::create_directories(out);
    pid_t pid = spawn_talkhead({"train", mini_corpus().string(), "--split", split, "-o", (out / "m.thm").string(),
                                "--cache", cache.string()});
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(stop.after_ms));
    ASSERT_EQ(::kill(pid, stop.signal), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    // The handler removes open temporaries and exits with the shell's convention, 128 + signal;
    // a signal that arrives before main() installs it (a loaded machine) kills the process
    // before it has written anything.
    const bool handled = WIFEXITED(status) && WEXITSTATUS(status) == 128 + stop.signal;
    const bool before_main = WIFSIGNALED(status) && WTERMSIG(status) == stop.signal;
    EXPECT_TRUE(handled || before_main) << "status " << status;
    EXPECT_FALSE(std::filesystem::exists(out / "m.thm"));
    EXPECT_EQ(temporaries_under(dir), std::vector<std::string>{});
    auto check = run_talkhead("cache check --cache " + quote(cache.string()));
    EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
  }
  // The cache the interrupted runs left is used as it is: preparing again succeeds from it.
  auto r = run_talkhead("-q prepare " + quote(mini_corpus().string()) + " --split " + quote(split) + " --cache " +
                        quote(cache.string()) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto first = nlohmann::json::parse(r.out);
  EXPECT_EQ(first["sentences"], 40);
  // 13.8 s of interrupted runs prepared some sentences into the cache; they are used.
  EXPECT_GE(first["cache_hits"].get<int>(), 1);
  // And now every sentence is there: a second pass computes nothing.
  r = run_talkhead("-q prepare " + quote(mini_corpus().string()) + " --split " + quote(split) + " --cache " +
                   quote(cache.string()) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["cache_hits"], 40);
}
