// Runs the talkhead binary as a user would, capturing exit status and both streams.
#pragma once
#include <string>

namespace talkhead::test {
struct RunResult {
  int exit_code = -1;  // -1 if killed by a signal
  bool signaled = false;
  std::string out, err;
};
// `args` is appended to the binary's path and run by /bin/sh; quote paths yourself.
RunResult run_talkhead(const std::string& args);
std::string quote(const std::string& s);
}  // namespace talkhead::test
