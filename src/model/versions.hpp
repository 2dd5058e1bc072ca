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

}  // namespace talkhead
