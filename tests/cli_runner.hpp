// Runs the talkhead binary as a user would, capturing exit status and both streams.
#pragma once
#include <filesystem>
#include <string>

namespace talkhead::test {
struct RunResult {
  int exit_code = -1;  // -1 if killed by a signal
  bool signaled = false;
  std::string out, err;
  long peak_rss_kb = 0;  // the largest resident set of the run (its shell and the binary)
};
// `args` is appended to the binary's path and run by /bin/sh; quote paths yourself. Standard
// input is `input` (empty: /dev/null).
RunResult run_talkhead(const std::string& args, const std::filesystem::path& input = {});
// The same for another program (e.g. a bench tool beside the talkhead binary).
RunResult run_program(const std::filesystem::path& program, const std::string& args,
                      const std::filesystem::path& input = {});
std::string quote(const std::string& s);

int lines(const std::string& s);
// The whole file, or "" if it cannot be read.
std::string slurp(const std::filesystem::path& p);
// Writes `text` to `p`, creating its directory.
void put(const std::filesystem::path& p, const std::string& text);
// Expects exit 1, not a signal, and exactly one line on stderr naming `file`.
void expect_input_error(const RunResult& r, const std::string& file);
}  // namespace talkhead::test
