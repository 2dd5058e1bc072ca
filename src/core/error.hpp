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

// For parallel work, where no exception may leave an OpenMP region (std::terminate): call in a
// catch (...) block; returns the exception being handled as the error a user can act on,
// naming `item` (a file, a corpus sentence, a state): an InputError as it is; std::bad_alloc
// as "ITEM: out of memory while DOING"; any other exception (a library's, raised by this
// item's data, e.g. a PCA of samples that do not vary) as "ITEM: DOING failed: MESSAGE".
// The caller keeps it (std::make_exception_ptr) and throws it after the region.
InputError item_error(const std::string& item, const std::string& doing);

// Throws InputError(origin, what) if x is NaN or infinite: non-finite numbers are stopped
// where they arise, not propagated into outputs.
void require_finite(double x, const std::string& origin, const std::string& what);

}  // namespace talkhead
