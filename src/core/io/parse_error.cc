#include "lifelong_mapping/io/parse_error.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <system_error>

namespace lifelong_mapping {
namespace io {
namespace {

std::string Format(const std::string& file, size_t line, const std::string& what) {
  std::string message = file;
  if (line > 0) message += ":" + std::to_string(line);
  return message + ": " + what;
}

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

// Keeps messages short even when a "field" is a whole binary blob.
std::string Quote(std::string_view field) {
  constexpr size_t kMax = 32;
  std::string quoted = "'" + std::string(field.substr(0, kMax));
  if (field.size() > kMax) quoted += "...";
  return quoted + "'";
}

}  // namespace

ParseError::ParseError(const std::string& file, size_t line, const std::string& what)
    : std::runtime_error(Format(file, line, what)), file_(file), line_(line), reason_(what) {}

std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t i = 0;
  const size_t n = line.size();
  while (i < n) {
    while (i < n && IsSpace(line[i])) ++i;
    if (i >= n) break;
    const size_t start = i;
    while (i < n && !IsSpace(line[i])) ++i;
    fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

double ParseDouble(std::string_view field, const std::string& file, size_t line, const std::string& what) {
  std::string_view digits = field;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);  // from_chars rejects '+'
  double value = 0.0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (digits.empty() || error != std::errc() || end != digits.data() + digits.size()) {
    throw ParseError(file, line, what + ": " + Quote(field) + " is not a number");
  }
  if (!std::isfinite(value)) throw ParseError(file, line, what + ": " + Quote(field) + " is not a finite number");
  return value;
}

int64_t ParseInt(std::string_view field, const std::string& file, size_t line, const std::string& what) {
  std::string_view digits = field;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  int64_t value = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (digits.empty() || error != std::errc() || end != digits.data() + digits.size()) {
    throw ParseError(file, line, what + ": " + Quote(field) + " is not an integer");
  }
  return value;
}

void RequireNotDirectory(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw ParseError(path, 0, "is a directory, not a file");
}

}  // namespace io
}  // namespace lifelong_mapping
