#include "lifelong_mapping/local_maps/local_map.h"

#include <limits>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "lifelong_mapping/grid/ray_caster.h"

namespace lifelong_mapping {
namespace local_maps {

namespace {

constexpr char kMagic[4] = {'L', 'M', 'L', 'M'};
// 4 added the cells' sessions; 3 holds only the known rectangle's cells; 2 added frame_in_anchor
// (1 is read as the identity).
constexpr uint8_t kFormatVersion = 4;  // written with cell sessions; 3 without
constexpr int kBlock = 32;  // the cells held grow in blocks of this many cells

int8_t ToUnits(float log_odds) {
  return static_cast<int8_t>(std::clamp(std::lround(log_odds / LocalMap::kLogOddsPerUnit), -127L, 127L));
}

template <typename T>
void Put(std::vector<uint8_t>* out, const T& value) {
  const auto* p = reinterpret_cast<const uint8_t*>(&value);
  out->insert(out->end(), p, p + sizeof(T));
}

template <typename T>
T Get(const std::vector<uint8_t>& in, size_t* offset) {
  if (*offset + sizeof(T) > in.size()) throw std::runtime_error("local map bytes: truncated header");
  T value;
  std::memcpy(&value, in.data() + *offset, sizeof(T));
  *offset += sizeof(T);
  return value;
}

// The bounding rectangle of the non-zero cells of a CV_8S raster; empty if none. Not
// cv::boundingRect(mask): OpenCV 4.6 under-reports the width of some masks (opencv#24217, fixed
// in 4.10), which here would drop known cells. O(cells).
cv::Rect NonZeroBounds(const cv::Mat& units) {
  int c0 = units.cols, c1 = -1, r0 = units.rows, r1 = -1;
  for (int r = 0; r < units.rows; ++r) {
    const int8_t* row = units.ptr<int8_t>(r);
    for (int c = 0; c < units.cols; ++c) {
      if (row[c] == 0) continue;
      c0 = std::min(c0, c), c1 = std::max(c1, c);
      r0 = std::min(r0, r), r1 = r;
    }
  }
  return c1 < 0 ? cv::Rect() : cv::Rect(c0, r0, c1 - c0 + 1, r1 - r0 + 1);
}

// A raster of int8 units as PNG (8-bit, lossless): shifted to 0..254.
std::vector<uint8_t> EncodeUnits(const cv::Mat& units, LocalMapId id) {
  cv::Mat shifted;
  units.convertTo(shifted, CV_8U, 1.0, 127.0);
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", shifted, png)) throw std::runtime_error("local map " + std::to_string(id) + ": PNG encoding failed");
  return png;
}

// The units of EncodeUnits' bytes, which must hold a raster of `size`; empty if they do not.
cv::Mat DecodeUnits(const std::vector<uint8_t>& png, const cv::Size& size) {
  const cv::Mat shifted = png.empty() ? cv::Mat() : cv::imdecode(png, cv::IMREAD_UNCHANGED);
  if (shifted.empty() || shifted.type() != CV_8U || shifted.size() != size) return cv::Mat();
  cv::Mat units;
  shifted.convertTo(units, CV_8S, 1.0, -127.0);
  return units;
}

// Serialize's cell bytes (format 4): the size of the units' PNG (uint32), that PNG, then the
// cells' sessions as a 16-bit PNG.
std::vector<uint8_t> EncodeCells(const cv::Mat& units, const cv::Mat& sessions, LocalMapId id) {
  std::vector<uint8_t> out(4);
  const std::vector<uint8_t> png = EncodeUnits(units, id);
  const auto size = static_cast<uint32_t>(png.size());
  std::memcpy(out.data(), &size, 4);
  out.insert(out.end(), png.begin(), png.end());
  std::vector<uint8_t> sessions_png;
  if (!cv::imencode(".png", sessions, sessions_png)) {
    throw std::runtime_error("local map " + std::to_string(id) + ": PNG encoding failed");
  }
  out.insert(out.end(), sessions_png.begin(), sessions_png.end());
  return out;
}

// The units and sessions of EncodeCells' bytes, which must hold rasters of `size`; false if they
// do not.
bool DecodeCells(const std::vector<uint8_t>& bytes, const cv::Size& size, cv::Mat* units, cv::Mat* sessions) {
  uint32_t png_size = 0;
  if (bytes.size() < 4) return false;
  std::memcpy(&png_size, bytes.data(), 4);
  if (png_size > bytes.size() - 4) return false;
  *units = DecodeUnits(std::vector<uint8_t>(bytes.begin() + 4, bytes.begin() + 4 + png_size), size);
  const std::vector<uint8_t> rest(bytes.begin() + 4 + png_size, bytes.end());
  *sessions = rest.empty() ? cv::Mat() : cv::imdecode(rest, cv::IMREAD_UNCHANGED);
  return !units->empty() && !sessions->empty() && sessions->type() == CV_16U && sessions->size() == size;
}

uint16_t CellSessionOf(int32_t session) {
  return static_cast<uint16_t>(std::clamp<int32_t>(session, 0, LocalMap::kMaxCellSession));
}

// A map's cell bytes: EncodeCells' with cell sessions, else EncodeUnits' (format 3).
std::vector<uint8_t> EncodeBlob(const cv::Mat& units, const cv::Mat& sessions, bool with_sessions, LocalMapId id) {
  return with_sessions ? EncodeCells(units, sessions, id) : EncodeUnits(units, id);
}
// Its units and, with cell sessions, sessions (else `sessions` is left empty); false if corrupt.
bool DecodeBlob(const std::vector<uint8_t>& bytes, const cv::Size& size, bool with_sessions, cv::Mat* units,
                cv::Mat* sessions) {
  if (with_sessions) return DecodeCells(bytes, size, units, sessions);
  *units = DecodeUnits(bytes, size);
  return !units->empty();
}

}  // namespace

LocalMap::LocalMap(LocalMapId id, pose_graph::NodeId anchor, int32_t session, double created_stamp,
                   const LocalMapOptions& options, const geometry::Pose2& frame_in_anchor)
    : id_(id),
      anchor_(anchor),
      session_(session),
      created_stamp_(created_stamp),
      options_(options),
      frame_in_anchor_(frame_in_anchor),
      anchor_in_frame_(geometry::Inverse(frame_in_anchor)) {
  size_ = std::max(1, static_cast<int>(std::lround(options.size / options.resolution)));
  // Centred on the frame's origin: with an even count (ValidateOptions refuses an odd one for
  // new maps) the cell edges lie on the render lattice wherever the frame does. A map of an odd
  // count loaded from an older store keeps the origin it was cast with.
  origin_ = Eigen::Vector2d(-0.5 * size_ * options.resolution, -0.5 * size_ * options.resolution);
}

void LocalMap::Clear() {
  cells_.release();
  sessions_.release();
  packed_.reset();
  encoded_.reset();
  stored_ = known_bounds_ = cv::Rect();
  ++version_;
}

LocalMap LocalMap::Copy() const {
  LocalMap copy = *this;
  copy.cells_ = cells_.clone();
  copy.sessions_ = sessions_.clone();
  return copy;
}

void LocalMap::ResetCells(const LocalMap& earlier) {
  if (earlier.id_ != id_ || earlier.size_ != size_) {
    throw std::invalid_argument("local map " + std::to_string(id_) + ": cells of map " + std::to_string(earlier.id_) +
                                " (" + std::to_string(earlier.size_) + " cells a side) are not an earlier state of it");
  }
  cells_ = earlier.cells_.clone();
  sessions_ = earlier.sessions_.clone();
  stored_ = earlier.stored_;
  known_bounds_ = earlier.known_bounds_;
  packed_ = earlier.packed_;  // unpacked when next cast into
  encoded_ = earlier.encoded_;  // the bytes of those cells, if `earlier` kept them
  version_ = std::max(version_, earlier.version_) + 1;
}

void LocalMap::Store(const cv::Rect& needed) {
  if (needed.empty() || (stored_ & needed) == needed) return;
  const cv::Rect want = stored_.empty() ? needed : (stored_ | needed);
  const int x0 = want.x / kBlock * kBlock, y0 = want.y / kBlock * kBlock;
  const int x1 = std::min(size_, (want.x + want.width + kBlock - 1) / kBlock * kBlock);
  const int y1 = std::min(size_, (want.y + want.height + kBlock - 1) / kBlock * kBlock);
  const cv::Rect grown(x0, y0, x1 - x0, y1 - y0);
  cv::Mat cells(grown.height, grown.width, CV_8S, cv::Scalar(0));
  if (!stored_.empty()) cells_.copyTo(cells(stored_ - grown.tl()));
  cells_ = cells;
  if (options_.cell_sessions) {
    cv::Mat sessions(grown.height, grown.width, CV_16U, cv::Scalar(0));
    if (!stored_.empty()) sessions_.copyTo(sessions(stored_ - grown.tl()));
    sessions_ = sessions;
  }
  stored_ = grown;
}

void LocalMap::RefusePacked(const char* what) const {
  throw std::logic_error("local map " + std::to_string(id_) + ": " + what + " of a packed map (Unpack() first)");
}

cv::Mat LocalMap::KnownCells() const {
  if (known_bounds_.empty()) return cv::Mat();
  if (!packed_) return cells_(known_bounds_ - stored_.tl());
  cv::Mat units;
  if (options_.cell_sessions) {
    uint32_t png_size = 0;
    std::memcpy(&png_size, packed_->data(), 4);  // EncodeCells' bytes, checked when packed
    units = DecodeUnits(std::vector<uint8_t>(packed_->begin() + 4, packed_->begin() + 4 + png_size), known_bounds_.size());
  } else {
    units = DecodeUnits(*packed_, known_bounds_.size());
  }
  if (units.empty()) throw std::runtime_error("local map " + std::to_string(id_) + ": corrupt packed cells");
  return units;
}

cv::Mat LocalMap::KnownSessions() const {
  if (known_bounds_.empty()) return cv::Mat();
  if (!options_.cell_sessions) {
    cv::Mat sessions(known_bounds_.size(), CV_16U, cv::Scalar(0));
    sessions.setTo(cv::Scalar(CellSessionOf(session_)), KnownCells() != 0);
    return sessions;
  }
  if (!packed_) return sessions_(known_bounds_ - stored_.tl());
  cv::Mat units, sessions;
  if (!DecodeCells(*packed_, known_bounds_.size(), &units, &sessions)) {
    throw std::runtime_error("local map " + std::to_string(id_) + ": corrupt packed cells");
  }
  return sessions;
}

int LocalMap::CellSession(int col, int row) const {
  if (packed_) RefusePacked("CellSession");
  if (!options_.cell_sessions) return Units(col, row) != 0 ? CellSessionOf(session_) : 0;
  if (!stored_.contains(cv::Point(col, row))) return 0;
  return sessions_.at<uint16_t>(row - stored_.y, col - stored_.x);
}

void LocalMap::Pack() {
  if (packed_) return;
  if (!known_bounds_.empty()) {
    packed_ = encoded_ ? std::move(encoded_)
                       : std::make_shared<const std::vector<uint8_t>>(
                             EncodeBlob(KnownCells(), KnownSessions(), options_.cell_sessions, id_));
  }
  encoded_.reset();
  cells_.release();
  sessions_.release();
  stored_ = cv::Rect();
}

void LocalMap::Unpack() {
  if (!packed_) return;
  cv::Mat units, sessions;
  if (!DecodeBlob(*packed_, known_bounds_.size(), options_.cell_sessions, &units, &sessions)) {
    throw std::runtime_error("local map " + std::to_string(id_) + ": corrupt packed cells");
  }
  encoded_ = std::move(packed_);  // still the bytes of these cells, until a scan changes them
  packed_.reset();
  Store(known_bounds_);
  units.copyTo(cells_(known_bounds_ - stored_.tl()));
  if (options_.cell_sessions) sessions.copyTo(sessions_(known_bounds_ - stored_.tl()));
}

cv::Mat LocalMap::FullCells() const {
  cv::Mat full(size_, size_, CV_8S, cv::Scalar(0));
  if (!known_bounds_.empty()) KnownCells().copyTo(full(known_bounds_));
  return full;
}

// Seed 000 Eq. 4: the scan's log-odds added into the map's cells (clamped), in the anchor's frame.
void LocalMap::Integrate(const sensor::LaserScan& scan, const geometry::Pose2& robot_in_anchor, int32_t session) {
  Unpack();
  encoded_.reset();
  const grid::RayCastOptions& ray = options_.ray;
  const int miss = ToUnits(ray.miss_log_odds), hit = ToUnits(ray.hit_log_odds);
  const int lo = ToUnits(ray.min_log_odds), hi = ToUnits(ray.max_log_odds);
  // The rectangle of the cells written, kept as corners while casting (4 compares per cell).
  int c0 = known_bounds_.x, r0 = known_bounds_.y;
  int c1 = known_bounds_.x + known_bounds_.width, r1 = known_bounds_.y + known_bounds_.height;  // exclusive
  if (known_bounds_.empty()) c0 = r0 = std::numeric_limits<int>::max(), c1 = r1 = std::numeric_limits<int>::min();
  const auto grow = [&](int c, int r) {
    c0 = std::min(c0, c), c1 = std::max(c1, c + 1);
    r0 = std::min(r0, r), r1 = std::max(r1, r + 1);
  };
  const geometry::Pose2 robot_in_frame = geometry::Compose(anchor_in_frame_, robot_in_anchor);
  const cv::Size size(size_, size_);
  Store(grid::CastBounds(robot_in_frame, scan, ray, origin_, options_.resolution, size));
  const int sx = stored_.x, sy = stored_.y;
  const uint16_t cell_session = CellSessionOf(session < 0 ? session_ : session);
  const bool record = options_.cell_sessions;
  grid::CastScan(
      robot_in_frame, scan, ray, origin_, options_.resolution, size,
      [&](int c, int r) {
        int8_t& v = cells_.at<int8_t>(r - sy, c - sx);
        v = static_cast<int8_t>(std::clamp(v + miss, lo, hi));
        if (record) sessions_.at<uint16_t>(r - sy, c - sx) = cell_session;
        grow(c, r);
      },
      [&](int c, int r) {
        int8_t& v = cells_.at<int8_t>(r - sy, c - sx);
        v = static_cast<int8_t>(std::clamp(v + hit, lo, hi));
        if (record) sessions_.at<uint16_t>(r - sy, c - sx) = cell_session;
        grow(c, r);
      });
  if (c1 > c0) known_bounds_ = cv::Rect(c0, r0, c1 - c0, r1 - r0);
  ++version_;
}

namespace {
grid::CellState StateOfUnits(int units, const grid::RayCastOptions& ray) {
  const float v = static_cast<float>(units) * LocalMap::kLogOddsPerUnit;
  if (v > ray.occupied_threshold) return grid::CellState::kOccupied;
  if (v < ray.free_threshold) return grid::CellState::kFree;
  return grid::CellState::kUnknown;
}
}  // namespace

// Seed 000 Eq. 1.
grid::CellState LocalMap::State(int col, int row) const { return StateOfUnits(Units(col, row), options_.ray); }

LocalMap::StateCounts LocalMap::CountStates() const {
  StateCounts counts;
  const cv::Mat known = KnownCells();
  for (int r = 0; r < known.rows; ++r) {
    const int8_t* row = known.ptr<int8_t>(r);
    for (int c = 0; c < known.cols; ++c) {
      const grid::CellState state = StateOfUnits(row[c], options_.ray);
      counts.occupied += state == grid::CellState::kOccupied;
      counts.free += state == grid::CellState::kFree;
    }
  }
  // The cells outside the known rectangle are 0 units.
  const size_t outside = static_cast<size_t>(size_) * size_ - known.total();
  const grid::CellState zero = StateOfUnits(0, options_.ray);
  counts.occupied += zero == grid::CellState::kOccupied ? outside : 0;
  counts.free += zero == grid::CellState::kFree ? outside : 0;
  counts.unknown = static_cast<size_t>(size_) * size_ - counts.occupied - counts.free;
  return counts;
}

size_t LocalMap::CountCells(grid::CellState state) const {
  const StateCounts counts = CountStates();
  if (state == grid::CellState::kOccupied) return counts.occupied;
  if (state == grid::CellState::kFree) return counts.free;
  return counts.unknown;
}

bool LocalMap::Covers(const Eigen::Vector2d& point_in_anchor) const {
  const Eigen::Vector2d p = anchor_in_frame_ * point_in_anchor;
  const double extent = size_ * options_.resolution;
  return p.x() >= origin_.x() && p.y() >= origin_.y() && p.x() < origin_.x() + extent && p.y() < origin_.y() + extent;
}

std::vector<uint8_t> LocalMap::Serialize() const {
  std::vector<uint8_t> out(kMagic, kMagic + 4);
  Put(&out, options_.cell_sessions ? kFormatVersion : uint8_t{3});
  Put(&out, id_);
  Put(&out, anchor_);
  Put(&out, session_);
  Put(&out, created_stamp_);
  Put(&out, version_);
  Put(&out, options_.resolution);
  Put(&out, frame_in_anchor_.x);
  Put(&out, frame_in_anchor_.y);
  Put(&out, frame_in_anchor_.theta);
  Put(&out, static_cast<int32_t>(size_));
  Put(&out, static_cast<int32_t>(size_));
  // The known rectangle (every cell outside holds 0), then its cells (int8 units shifted to
  // 0..254 so that PNG, 8-bit and lossless, can hold them; with cell sessions as EncodeCells,
  // their sessions after them); nothing for an empty map.
  for (int v : {known_bounds_.x, known_bounds_.y, known_bounds_.width, known_bounds_.height}) Put(&out, static_cast<int32_t>(v));
  if (known_bounds_.empty()) return out;
  if (packed_ || encoded_) {
    const std::vector<uint8_t>& png = packed_ ? *packed_ : *encoded_;
    out.insert(out.end(), png.begin(), png.end());
  } else {
    const std::vector<uint8_t> cells = EncodeBlob(KnownCells(), KnownSessions(), options_.cell_sessions, id_);
    out.insert(out.end(), cells.begin(), cells.end());
  }
  return out;
}

LocalMap LocalMap::Deserialize(const std::vector<uint8_t>& bytes, const LocalMapOptions& options, bool packed) {
  if (bytes.size() < 4 || std::memcmp(bytes.data(), kMagic, 4) != 0) {
    throw std::runtime_error("local map bytes: not a lifelong_mapping local map (bad magic)");
  }
  size_t offset = 4;
  const auto format = Get<uint8_t>(bytes, &offset);
  if (format < 1 || format > kFormatVersion) {
    throw std::runtime_error("local map bytes: unknown format version " + std::to_string(format));
  }
  const auto id = Get<LocalMapId>(bytes, &offset);
  const auto anchor = Get<pose_graph::NodeId>(bytes, &offset);
  const auto session = Get<int32_t>(bytes, &offset);
  const auto created = Get<double>(bytes, &offset);
  const auto version = Get<uint64_t>(bytes, &offset);
  const auto resolution = Get<double>(bytes, &offset);
  geometry::Pose2 frame;
  if (format >= 2) {
    frame.x = Get<double>(bytes, &offset);
    frame.y = Get<double>(bytes, &offset);
    frame.theta = Get<double>(bytes, &offset);
  }
  const auto width = Get<int32_t>(bytes, &offset);
  const auto height = Get<int32_t>(bytes, &offset);
  if (!(resolution > 0.0) || width <= 0 || height <= 0 || width != height) {
    throw std::runtime_error("local map bytes: invalid geometry");
  }
  // Format 3: the rectangle the cells cover; before, all of the grid.
  cv::Rect rect(0, 0, width, height);
  if (format >= 3) {
    rect.x = Get<int32_t>(bytes, &offset), rect.y = Get<int32_t>(bytes, &offset);
    rect.width = Get<int32_t>(bytes, &offset), rect.height = Get<int32_t>(bytes, &offset);
    if (rect.width < 0 || rect.height < 0 || (rect & cv::Rect(0, 0, width, height)) != rect) {
      throw std::runtime_error("local map " + std::to_string(id) + ": cell rectangle outside the grid");
    }
  }
  LocalMapOptions restored = options;
  restored.resolution = resolution;
  restored.size = width * resolution;
  LocalMap map(id, anchor, session, created, restored, frame);
  map.version_ = version;
  std::vector<uint8_t> data(bytes.begin() + static_cast<long>(offset), bytes.end());
  if (rect.empty() && data.empty()) return map;  // nothing known
  uint8_t form = format;  // of `data`
  if (format >= 4 && !restored.cell_sessions) {
    // Sessions not wanted: the units' PNG inside is format 3's cell bytes, taken as they are.
    uint32_t png_size = 0;
    if (data.size() < 4) throw std::runtime_error("local map " + std::to_string(id) + ": corrupt cell data");
    std::memcpy(&png_size, data.data(), 4);
    if (png_size > data.size() - 4) throw std::runtime_error("local map " + std::to_string(id) + ": corrupt cell data");
    data = std::vector<uint8_t>(data.begin() + 4, data.begin() + 4 + png_size);
    form = 3;
  }
  cv::Mat units, sessions;
  if (form >= 4) {
    if (!DecodeCells(data, rect.size(), &units, &sessions)) units.release();
  } else {
    units = DecodeUnits(data, rect.size());
  }
  if (!units.empty() && restored.cell_sessions && sessions.empty()) {
    // Bytes without sessions: every known cell reads the map's own.
    sessions = cv::Mat(units.size(), CV_16U, cv::Scalar(0));
    sessions.setTo(cv::Scalar(CellSessionOf(session)), units != 0);
  }
  if (units.empty()) throw std::runtime_error("local map " + std::to_string(id) + ": corrupt cell data");
  // Only the cells holding non-zero units are kept (an old format holds the whole grid).
  const cv::Rect known = NonZeroBounds(units);
  if (known.empty()) return map;
  map.known_bounds_ = known + rect.tl();
  if (packed) {
    // The bytes given when they hold exactly the known cells in the form this map keeps (with
    // or without sessions), else those cells encoded again.
    const bool exact = (form >= 4) == restored.cell_sessions && known.size() == rect.size();
    map.packed_ = std::make_shared<const std::vector<uint8_t>>(
        exact ? std::move(data)
              : EncodeBlob(units(known), restored.cell_sessions ? sessions(known) : cv::Mat(), restored.cell_sessions, id));
    return map;
  }
  map.Store(known + rect.tl());
  units(known).copyTo(map.cells_(known + rect.tl() - map.stored_.tl()));
  if (restored.cell_sessions) sessions(known).copyTo(map.sessions_(known + rect.tl() - map.stored_.tl()));
  return map;
}

}  // namespace local_maps
}  // namespace lifelong_mapping
