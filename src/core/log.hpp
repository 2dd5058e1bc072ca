// Logging with levels (spdlog), always to stderr: a library must leave stdout to its caller
// (the CLI prints JSON there). The CLI sets the level from --verbose/--quiet.
#pragma once
#include <spdlog/spdlog.h>

namespace talkhead {
// The library's logger ("talkhead", stderr, "[level] message"), made on first use (or the
// program's own logger of that name, when it registered one first); info level until
// init_logging() says otherwise. Thread-safe.
spdlog::logger& logger();
// Sets logger()'s level.
void init_logging(spdlog::level::level_enum level);
}  // namespace talkhead
