#include "serve/static_files.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <sstream>

namespace talkhead::serve {
namespace {

const std::map<std::string, std::string>& content_types() {
  static const std::map<std::string, std::string> types = {
      {".html", "text/html; charset=utf-8"}, {".js", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},   {".png", "image/png"},
      {".svg", "image/svg+xml"},             {".ico", "image/x-icon"},
      {".json", "application/json"},         {".txt", "text/plain; charset=utf-8"}};
  return types;
}

bool is_plain_name(const std::string& name) {
  if (name.empty() || name.front() == '.') return false;
  return std::all_of(name.begin(), name.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '.' || c == '-' || c == '_';
  });
}

}  // namespace

Answer static_file(const std::filesystem::path& root, const std::string& path) {
  const Answer missing = error_answer(404, "no file " + path);
  if (root.empty() || path.empty() || path.front() != '/') return missing;
  const std::string name = path == "/" ? "index.html" : path.substr(1);
  if (!is_plain_name(name)) return missing;
  const auto type = content_types().find(std::filesystem::path(name).extension().string());
  if (type == content_types().end()) return missing;
  std::error_code ec;
  const std::filesystem::path file = root / name;
  if (!std::filesystem::is_regular_file(file, ec)) return missing;
  std::ifstream in(file, std::ios::binary);
  std::ostringstream body;
  body << in.rdbuf();
  if (!in) return error_answer(500, "cannot read " + name);
  return {200, type->second, body.str(), {}};
}

}  // namespace talkhead::serve
