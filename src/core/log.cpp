#include "core/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

namespace talkhead {

spdlog::logger& logger() {
  static const std::shared_ptr<spdlog::logger> instance = [] {
    if (auto existing = spdlog::get("talkhead")) return existing;
    auto l = spdlog::stderr_color_mt("talkhead");
    l->set_pattern("%^[%l]%$ %v");
    l->set_level(spdlog::level::info);
    return l;
  }();
  return *instance;
}

void init_logging(spdlog::level::level_enum level) { logger().set_level(level); }

}  // namespace talkhead
