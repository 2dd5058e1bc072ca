// JSON on stdout for --json. File names on Linux are bytes and JSON text is Unicode, so a
// name that is not UTF-8 is printed with U+FFFD in place of each bad byte, never an error.
#pragma once
#include <iostream>
#include <nlohmann/json.hpp>

namespace talkhead::cli {

inline void print_json(const nlohmann::json& j) {
  std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
}

}  // namespace talkhead::cli
