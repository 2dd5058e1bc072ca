// The web page's files: GET /NAME answered from one folder, nothing outside it.
//
// Contract: "/" is index.html; a path is served only when it is one name of letters, digits,
// '.', '-' or '_' (not starting with '.') naming a regular file directly in `root` with a
// known type (.html .js .css .png .svg .ico .json .txt); otherwise 404. Never throws.
#pragma once
#include <filesystem>
#include <string>

#include "serve/service.hpp"

namespace talkhead::serve {

Answer static_file(const std::filesystem::path& root, const std::string& path);

}  // namespace talkhead::serve
