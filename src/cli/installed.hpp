// Where the install (and the build tree, by links) puts talkhead's data: the embedded corpus
// and the service's web page, BINDIR/../share/talkhead/NAME beside the running binary.
#pragma once
#include <filesystem>
#include <string>

namespace talkhead::cli {

// The folder `name` beside the binary; empty when the binary's own path cannot be read.
inline std::filesystem::path installed_data(const std::string& name) {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  return exe.parent_path().parent_path() / TALKHEAD_DATADIR / "talkhead" / name;
}

}  // namespace talkhead::cli
