// `talkhead serve` as a child process for the service's tests: started with arguments, its
// port read from its first line, stopped by a signal; its stderr kept in a file.
#pragma once
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cli_runner.hpp"

namespace talkhead::test {

// The model and the speech the CTest fixture made (tests/support/train-test-model).
inline std::filesystem::path serve_fixture() {
  const char* dir = std::getenv("TALKHEAD_SERVE_FIXTURE");
  if (!dir) throw std::runtime_error("TALKHEAD_SERVE_FIXTURE is not set (the trained_test_model fixture's folder)");
  return dir;
}

class ServerProcess {
 public:
  // Starts TALKHEAD_BIN serve --model MODEL --port 0 ARGS; throws unless it prints its port in 60 s.
  ServerProcess(const std::filesystem::path& model, const std::vector<std::string>& args,
                const std::filesystem::path& log) {
    int out[2];
    if (::pipe(out) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], 1);
      std::FILE* err = std::fopen(log.c_str(), "w");
      if (err) ::dup2(::fileno(err), 2);
      ::close(out[0]);
      std::vector<std::string> argv{TALKHEAD_BIN, "serve", "--model", model.string(), "--port", "0"};
      argv.insert(argv.end(), args.begin(), args.end());
      std::vector<char*> c;
      for (auto& a : argv) c.push_back(a.data());
      c.push_back(nullptr);
      ::execv(c[0], c.data());
      ::_exit(127);
    }
    ::close(out[1]);
    out_ = ::fdopen(out[0], "r");
    std::string line;
    char buf[256];
    // The child prints its line once it listens, or exits (EOF); a minute at most.
    pollfd ready{out[0], POLLIN, 0};
    if (::poll(&ready, 1, 60000) == 1 && std::fgets(buf, sizeof buf, out_)) line = buf;
    if (line.find("listening on http://") != 0)
      throw std::runtime_error("the server did not start: '" + line + "'; its log: " + slurp(log));
    port_ = static_cast<unsigned short>(std::stoi(line.substr(line.rfind(':') + 1)));
  }
  ~ServerProcess() {
    if (pid_ > 0 && !waited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (out_) std::fclose(out_);
  }
  unsigned short port() const { return port_; }
  pid_t pid() const { return pid_; }

  // Sends `sig` and waits up to `seconds` for the exit; returns the exit code (-1: still running
  // or killed by a signal).
  int stop(int sig = SIGTERM, double seconds = 30) {
    ::kill(pid_, sig);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        waited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
  std::FILE* out_ = nullptr;
  unsigned short port_ = 0;
  bool waited_ = false;
};

}  // namespace talkhead::test
