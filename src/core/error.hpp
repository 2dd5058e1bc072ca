// Error types shared by every module.
//
// Contract: a problem with something the user supplied (a file, a value) is reported by
// throwing InputError, whose what() is one line "FILE: problem". The CLI turns it into one
// line on stderr and exit code 1. UsageError means the command line itself is wrong (exit 2).
// Anything else escaping is a bug in talkhead.
#pragma once
#include <stdexcept>
#include <string>

namespace talkhead {

class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, const std::string& problem)
      : std::runtime_error(file + ": " + problem), file_(file), problem_(problem) {}
  const std::string& file() const { return file_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  std::string problem_;
};

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws InputError(origin, what) if x is NaN or infinite: non-finite numbers are stopped
// where they arise, not propagated into outputs.
void require_finite(double x, const std::string& origin, const std::string& what);

}  // namespace talkhead
