#include "lifelong_mapping/io/carmen_log.h"

#include <bzlib.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string_view>

namespace lifelong_mapping {
namespace io {
namespace {

constexpr size_t kMaxWarnings = 100;

// Lines of a plain or bzip2-compressed file, decompressed while streaming (multi-stream .bz2
// files, as written by pbzip2, are read to their end).
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path), buffer_(1 << 16) {
    RequireNotDirectory(path);
    file_ = std::fopen(path.c_str(), "rb");
    if (file_ == nullptr) throw ParseError(path, 0, std::string("cannot open: ") + std::strerror(errno));
    unsigned char magic[3] = {0, 0, 0};
    const size_t got = std::fread(magic, 1, 3, file_);
    std::rewind(file_);
    if (got == 3 && magic[0] == 'B' && magic[1] == 'Z' && magic[2] == 'h') OpenBz2(nullptr, 0);
  }
  ~LineReader() {
    if (bz_ != nullptr) {
      int error = BZ_OK;
      BZ2_bzReadClose(&error, bz_);
    }
    if (file_ != nullptr) std::fclose(file_);
  }
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  // The next line without its '\n'; false at the end of the file. `line_number` is 1-based.
  bool Next(std::string* line, size_t* line_number) {
    line->clear();
    bool any = false;
    while (true) {
      if (pos_ == end_ && !Fill()) break;
      any = true;
      const char* begin = buffer_.data() + pos_;
      const void* newline = std::memchr(begin, '\n', end_ - pos_);
      if (newline != nullptr) {
        const size_t n = static_cast<const char*>(newline) - begin;
        line->append(begin, n);
        pos_ += n + 1;
        *line_number = ++line_number_;
        return true;
      }
      line->append(begin, end_ - pos_);
      pos_ = end_;
    }
    if (!any || line->empty()) return false;
    *line_number = ++line_number_;
    return true;
  }

 private:
  void OpenBz2(void* unused, int num_unused) {
    int error = BZ_OK;
    bz_ = BZ2_bzReadOpen(&error, file_, 0, 0, unused, num_unused);
    if (error != BZ_OK) {
      BZ2_bzReadClose(&error, bz_);
      bz_ = nullptr;
      throw ParseError(path_, 0, "bzip2: cannot start decompression");
    }
    is_bz2_ = true;
  }

  bool Fill() {
    pos_ = end_ = 0;
    if (done_) return false;
    if (!is_bz2_) {
      end_ = std::fread(buffer_.data(), 1, buffer_.size(), file_);
      if (end_ == 0) done_ = true;
      return end_ > 0;
    }
    while (true) {
      int error = BZ_OK;
      const int n = BZ2_bzRead(&error, bz_, buffer_.data(), static_cast<int>(buffer_.size()));
      if (error == BZ_DATA_ERROR_MAGIC && streams_ended_ > 0) {
        done_ = true;  // trailing bytes after the last stream are ignored, as bzip2 does
        return false;
      }
      if (error != BZ_OK && error != BZ_STREAM_END) {
        throw ParseError(path_, line_number_ + 1,
                         error == BZ_UNEXPECTED_EOF ? std::string("bzip2: file ends in the middle of a stream")
                                                    : "bzip2: corrupt compressed data (error " +
                                                          std::to_string(error) + ")");
      }
      if (error == BZ_STREAM_END) NextStream();
      if (n > 0) {
        end_ = static_cast<size_t>(n);
        return true;
      }
      if (done_) return false;
    }
  }

  // After the end of a stream: opens the next one (pbzip2 writes several), or marks the end.
  void NextStream() {
    ++streams_ended_;
    int error = BZ_OK;
    void* unused = nullptr;
    int num_unused = 0;
    BZ2_bzReadGetUnused(&error, bz_, &unused, &num_unused);
    std::vector<char> rest(static_cast<const char*>(unused), static_cast<const char*>(unused) + num_unused);
    BZ2_bzReadClose(&error, bz_);
    bz_ = nullptr;
    if (rest.empty()) {
      const int c = std::fgetc(file_);
      if (c == EOF) {
        done_ = true;
        return;
      }
      std::ungetc(c, file_);
    }
    bz_ = BZ2_bzReadOpen(&error, file_, 0, 0, rest.empty() ? nullptr : rest.data(), num_unused);
    if (error != BZ_OK) {
      BZ2_bzReadClose(&error, bz_);
      bz_ = nullptr;
      done_ = true;
    }
  }

  std::string path_;
  std::FILE* file_ = nullptr;
  BZFILE* bz_ = nullptr;
  bool is_bz2_ = false;
  bool done_ = false;
  int streams_ended_ = 0;
  std::vector<char> buffer_;
  size_t pos_ = 0;
  size_t end_ = 0;
  size_t line_number_ = 0;
};

using Fields = std::vector<std::string_view>;

// Checked access to the fields of one line, with errors that name the message type.
class LineParser {
 public:
  LineParser(const Fields& fields, const std::string& file, size_t line, const char* type)
      : fields_(fields), file_(file), line_(line), type_(type) {}

  double Double(size_t i, const char* what) const {
    return ParseDouble(fields_[i], file_, line_, std::string(type_) + ": " + what);
  }
  int64_t Int(size_t i, const char* what) const {
    return ParseInt(fields_[i], file_, line_, std::string(type_) + ": " + what);
  }
  [[noreturn]] void Fail(const std::string& why) const { throw ParseError(file_, line_, std::string(type_) + ": " + why); }
  // Requires fields [first, first + count) to exist, else fails saying what was expected there.
  void Require(size_t first, size_t count, const std::string& what) const {
    if (fields_.size() < first + count) {
      const size_t got = fields_.size() > first ? fields_.size() - first : 0;
      Fail("expected " + std::to_string(count) + " " + what + ", got " + std::to_string(got));
    }
  }
  void RequireExactly(size_t total) const {
    if (fields_.size() != total) {
      Fail("expected " + std::to_string(total) + " fields, got " + std::to_string(fields_.size()));
    }
  }
  size_t Count(size_t i, const char* what, int64_t max) const {
    const int64_t n = Int(i, what);
    if (n < 0 || n > max) Fail(std::string(what) + " " + std::to_string(n) + " is out of range");
    return static_cast<size_t>(n);
  }
  geometry::Pose2 Pose(size_t i, const char* what) const {
    return geometry::Pose2(Double(i, what), Double(i + 1, what), Double(i + 2, what));
  }
  size_t size() const { return fields_.size(); }

 private:
  const Fields& fields_;
  const std::string& file_;
  size_t line_;
  const char* type_;
};

constexpr int64_t kMaxBeams = 100000;

void ReadRanges(const LineParser& p, size_t first, size_t n, std::vector<float>* ranges) {
  ranges->resize(n);
  for (size_t i = 0; i < n; ++i) (*ranges)[i] = static_cast<float>(p.Double(first + i, "range"));
}

void ParseFlaser(const Fields& f, const std::string& file, size_t line, CarmenLog* log) {
  const LineParser p(f, file, line, "FLASER");
  p.Require(1, 1, "beam count");
  const size_t n = p.Count(1, "beam count", kMaxBeams);
  if (n == 0) p.Fail("scan has no beams");
  p.Require(2, n, "ranges");
  p.Require(2 + n, 9, "fields after the " + std::to_string(n) + " ranges (laser pose, odometry pose, ipc_timestamp ipc_hostname logger_timestamp)");
  p.RequireExactly(2 + n + 9);
  sensor::LaserScan scan;
  ReadRanges(p, 2, n, &scan.ranges);
  const geometry::Pose2 laser = p.Pose(2 + n, "laser pose");
  scan.odometry = p.Pose(2 + n + 3, "odometry pose");
  scan.stamp = p.Double(2 + n + 6, "ipc_timestamp");
  p.Double(2 + n + 8, "logger_timestamp");
  scan.has_odometry = true;
  scan.sensor_pose = geometry::Between(scan.odometry, laser);
  scan.angle_min = static_cast<float>(-M_PI / 2.0);
  scan.angle_increment = static_cast<float>(n % 2 == 1 && n > 1 ? M_PI / (n - 1) : M_PI / n);
  scan.range_min = 0.0f;
  scan.range_max = kCarmenMaxRange;
  scan.frame_id = "laser";
  log->scans.push_back(std::move(scan));
}

void ParseRobotLaser(const Fields& f, const std::string& file, size_t line, CarmenLog* log) {
  const LineParser p(f, file, line, "ROBOTLASER1");
  p.Require(1, 8, "laser parameters and beam count");
  sensor::LaserScan scan;
  p.Int(1, "laser_type");
  scan.angle_min = static_cast<float>(p.Double(2, "start_angle"));
  p.Double(3, "field_of_view");
  scan.angle_increment = static_cast<float>(p.Double(4, "angular_resolution"));
  scan.range_max = static_cast<float>(p.Double(5, "maximum_range"));
  p.Double(6, "accuracy");
  p.Int(7, "remission_mode");
  const size_t n = p.Count(8, "beam count", kMaxBeams);
  if (n == 0) p.Fail("scan has no beams");
  p.Require(9, n, "ranges");
  p.Require(9 + n, 1, "remission count");
  const size_t k = p.Count(9 + n, "remission count", kMaxBeams);
  p.Require(10 + n, k, "remissions");
  const size_t tail = 10 + n + k;
  p.Require(tail, 14, "fields after the remissions (laser pose, robot pose, tv rv forward_safety_dist side_safety_dist turn_axis, ipc_timestamp ipc_hostname logger_timestamp)");
  p.RequireExactly(tail + 14);
  ReadRanges(p, 9, n, &scan.ranges);
  for (size_t i = 0; i < k; ++i) p.Double(10 + n + i, "remission");
  const geometry::Pose2 laser = p.Pose(tail, "laser pose");
  scan.odometry = p.Pose(tail + 3, "robot pose");
  for (size_t i = 6; i < 11; ++i) p.Double(tail + i, "velocity/safety field");
  scan.stamp = p.Double(tail + 11, "ipc_timestamp");
  p.Double(tail + 13, "logger_timestamp");
  if (!(scan.angle_increment > 0.0f)) p.Fail("angular_resolution must be positive");
  scan.has_odometry = true;
  scan.sensor_pose = geometry::Between(scan.odometry, laser);
  scan.range_min = 0.0f;
  scan.frame_id = "laser";
  log->scans.push_back(std::move(scan));
}

void ParseOdom(const Fields& f, const std::string& file, size_t line, CarmenLog* log) {
  const LineParser p(f, file, line, "ODOM");
  p.RequireExactly(10);
  sensor::OdometryReading odom;
  odom.pose = p.Pose(1, "pose");
  odom.v = p.Double(4, "tv");
  odom.w = p.Double(5, "rv");
  p.Double(6, "accel");
  odom.stamp = p.Double(7, "ipc_timestamp");
  p.Double(9, "logger_timestamp");
  log->odometry.push_back(odom);
}

}  // namespace

bool ParseCarmenLine(const std::string& line, const std::string& file, size_t line_number, CarmenLog* log) {
  const Fields fields = SplitFields(line);
  if (fields.empty() || fields[0].front() == '#') return false;
  const std::string_view type = fields[0];
  if (type == "FLASER") {
    ParseFlaser(fields, file, line_number, log);
  } else if (type == "ROBOTLASER1") {
    ParseRobotLaser(fields, file, line_number, log);
  } else if (type == "ODOM") {
    ParseOdom(fields, file, line_number, log);
  } else {
    return false;
  }
  return true;
}

CarmenLog ReadCarmenLog(const std::string& path, const CarmenReadOptions& options) {
  CarmenLog log;
  LineReader reader(path);
  std::string line;
  size_t line_number = 0;
  while (reader.Next(&line, &line_number)) {
    if (options.max_scans > 0 && log.scans.size() >= options.max_scans) break;
    try {
      ParseCarmenLine(line, path, line_number, &log);
    } catch (const ParseError& error) {
      if (options.strict) throw;
      ++log.skipped_lines;
      if (log.warnings.size() < kMaxWarnings) {
        log.warnings.push_back(std::string("skipped ") + error.what());
      }
    }
  }
  if (log.skipped_lines > log.warnings.size()) {
    log.warnings.push_back("... and " + std::to_string(log.skipped_lines - log.warnings.size()) +
                           " more malformed lines skipped");
  }
  return log;
}

}  // namespace io
}  // namespace lifelong_mapping
