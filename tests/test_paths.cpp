#include "test_paths.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

namespace talkhead::test {
std::filesystem::path temp_dir(const std::string& tag) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = tag + "_" + (info ? std::string(info->test_suite_name()) + "_" + info->name() : "x") + "_" +
                     std::to_string(::getpid());
  auto dir = std::filesystem::temp_directory_path() / "talkhead-tests" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}
}  // namespace talkhead::test
