#include "core/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

namespace talkhead {

spdlog::logger& log() {
  static const std::shared_ptr<spdlog::logger> logger = [] {
    auto l = spdlog::stderr_color_mt("talkhead");
    l->set_pattern("%^[%l]%$ %v");
    l->set_level(spdlog::level::info);
    return l;
  }();
  return *logger;
}

void init_logging(spdlog::level::level_enum level) { log().set_level(level); }

}  // namespace talkhead
