#include "cli_runner.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "test_paths.hpp"

namespace talkhead::test {

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

RunResult run_talkhead(const std::string& args, const std::filesystem::path& input) {
  return run_program(TALKHEAD_BIN, args, input);
}

RunResult run_program(const std::filesystem::path& program, const std::string& args, const std::filesystem::path& input) {
  auto dir = std::filesystem::temp_directory_path() / "talkhead-tests";
  std::filesystem::create_directories(dir);
  static int counter = 0;
  std::string tag = std::to_string(::getpid()) + "_" + std::to_string(counter++);
  auto out = dir / ("out_" + tag), err = dir / ("err_" + tag);
  const std::string in = input.empty() ? std::string("/dev/null") : quote(input.string());
  std::string cmd = quote(program.string()) + " " + args + " <" + in + " >" + quote(out) + " 2>" + quote(err);
  // fork + wait4 rather than system(): wait4 reports the peak memory of this run alone.
  int status = -1;
  struct rusage usage {};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  if (pid > 0) ::wait4(pid, &status, 0, &usage);
  RunResult r;
  r.peak_rss_kb = usage.ru_maxrss;
  if (WIFEXITED(status)) {
    r.exit_code = WEXITSTATUS(status);
    r.signaled = r.exit_code > 128;  // the shell reports a signalled child as 128+n
  } else {
    r.signaled = true;
  }
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

void put(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

void expect_input_error(const RunResult& r, const std::string& file) {
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_FALSE(r.signaled);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
}

}  // namespace talkhead::test
