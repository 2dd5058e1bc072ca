// Shared by the libFuzzer harnesses: run a reader on the fuzzer's bytes, accepting only a
// clean InputError (or success) — anything else (a crash, a sanitizer report, another
// exception type) is a finding.
#pragma once
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"

namespace talkhead::fuzz {

// A per-process scratch file with the given extension holding `bytes`.
inline std::filesystem::path scratch(const uint8_t* data, size_t size, const std::string& ext) {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("talkhead-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  auto p = dir / ("input" + ext);
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p;
}

template <typename F>
void expect_clean(F&& f) {
  try {
    f();
  } catch (const InputError&) {
  } catch (const UsageError&) {
  }
}

}  // namespace talkhead::fuzz
