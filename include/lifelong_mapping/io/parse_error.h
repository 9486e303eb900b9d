// The one error every dataset reader throws for a malformed input line: it names the file and the
// 1-based line so that a user can open the file at the offending place
// ("intel.clf:1234: FLASER: expected 180 ranges, got 17"), plus the checked field conversions
// that raise it, shared by the CARMEN, relations, trajectory and pose-graph readers.
#ifndef LIFELONG_MAPPING_IO_PARSE_ERROR_H_
#define LIFELONG_MAPPING_IO_PARSE_ERROR_H_

#include <cstddef>
#include <stdexcept>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace lifelong_mapping {
namespace io {

class ParseError : public std::runtime_error {
 public:
  // `line` is 1-based; 0 means "the whole file" (e.g. it cannot be opened) and is left out of
  // the message.
  ParseError(const std::string& file, size_t line, const std::string& what);

  const std::string& file() const { return file_; }
  size_t line() const { return line_; }
  // The message without the "file:line: " prefix.
  const std::string& reason() const { return reason_; }

 private:
  std::string file_;
  size_t line_;
  std::string reason_;
};

// The whitespace-separated fields of `line` (views into it; a trailing '\r' is whitespace).
std::vector<std::string_view> SplitFields(std::string_view line);

// `field` as a finite double / an integer; anything else (letters, trailing garbage, NaN, inf,
// out of range) throws ParseError(file, line, "<what>: '<field>' is not a (finite) number").
double ParseDouble(std::string_view field, const std::string& file, size_t line, const std::string& what);
int64_t ParseInt(std::string_view field, const std::string& file, size_t line, const std::string& what);

// Throws ParseError(path, 0, ...) when `path` is a directory: it opens as a stream that reads
// nothing, so a reader would report "no scans" or "no relation" instead of what is wrong.
void RequireNotDirectory(const std::string& path);

}  // namespace io
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_IO_PARSE_ERROR_H_
