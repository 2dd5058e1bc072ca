// The versions of talkhead and of the libraries that shape its numbers, so that work split
// between machines (talkhead.distributed) can refuse a worker that would compute other bytes.
//
// Contract: the same keys on every build; the values are fixed for a build on a machine
// (OpenBLAS names the CPU kernel it chose at run time, the compiler the target it built for).
#pragma once
#include <map>
#include <string>

namespace talkhead {

// talkhead, compiler and target, Eigen, OpenBLAS (with its kernel), FFmpeg's libraries, dlib.
std::map<std::string, std::string> library_versions();

// The entries in which `theirs` differs from `ours` ("NAME: OURS here, THEIRS there", comma
// separated); empty when they agree.
std::string version_differences(const std::map<std::string, std::string>& ours,
                                const std::map<std::string, std::string>& theirs);

}  // namespace talkhead
