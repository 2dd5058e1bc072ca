// Strict text parsing helpers for the readers of every module.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace talkhead {

// Splits on ASCII whitespace, dropping empty fields.
std::vector<std::string> split_ws(std::string_view line);
// Splits on one delimiter, keeping empty fields.
std::vector<std::string> split(std::string_view line, char delim);
std::string trim(std::string_view s);
// ASCII case mapping (label files, phone and word names are ASCII; other bytes are kept).
std::string to_lower(std::string_view s);
std::string to_upper(std::string_view s);
// Parses the whole field as a finite number; nullopt if it is not exactly one.
std::optional<double> parse_double(std::string_view s);
std::optional<long long> parse_int(std::string_view s);
// Lines of a text file, without their terminators (\n or \r\n).
std::vector<std::string> lines_of(const std::string& text);
// True if every byte sequence is valid UTF-8.
bool is_valid_utf8(std::string_view s);
// 64-bit FNV-1a, for cache keys and file checksums.
std::uint64_t fnv1a64(std::string_view data, std::uint64_t seed = 0xcbf29ce484222325ULL);
std::string hex64(std::uint64_t v);

}  // namespace talkhead
