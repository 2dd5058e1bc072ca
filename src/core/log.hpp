// Logging to stderr with levels (spdlog). The CLI sets the level from --verbose/--quiet.
#pragma once
#include <spdlog/spdlog.h>

namespace talkhead {
// Routes spdlog's default logger to stderr with a short "[level] message" pattern.
void init_logging(spdlog::level::level_enum level);
}  // namespace talkhead
