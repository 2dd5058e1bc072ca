#include "core/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

namespace talkhead {

void init_logging(spdlog::level::level_enum level) {
  auto logger = spdlog::stderr_color_mt("talkhead");
  logger->set_pattern("%^[%l]%$ %v");
  logger->set_level(level);
  spdlog::set_default_logger(logger);
}

}  // namespace talkhead
