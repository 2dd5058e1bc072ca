// Paths the tests read: the embedded corpus always; the shared corpus when present.
#pragma once
#include <filesystem>
#include <string>

namespace talkhead::test {
inline std::filesystem::path source_dir() { return TALKHEAD_SOURCE_DIR; }
inline std::filesystem::path mini_corpus() { return source_dir() / "data/grid-s1-mini"; }
inline std::filesystem::path shared_corpus() { return source_dir() / "../shared/corpus/grid-s1"; }
inline std::filesystem::path mini_video(const std::string& name) { return mini_corpus() / "video" / (name + ".mpg"); }
// A fresh empty directory under the system temp dir, unique per test.
std::filesystem::path temp_dir(const std::string& tag);
}  // namespace talkhead::test
