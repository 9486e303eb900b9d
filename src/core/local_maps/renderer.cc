#include "lifelong_mapping/local_maps/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <opencv2/imgproc.hpp>

namespace lifelong_mapping {
namespace local_maps {

namespace {

// The map-frame corners of a rectangle of a local map's cells (default: the whole grid) at its
// anchor pose.
std::vector<Eigen::Vector2d> Corners(const PlacedLocalMap& placed, cv::Rect cells = cv::Rect()) {
  const LocalMap& m = *placed.map;
  if (cells.empty()) cells = cv::Rect(0, 0, m.width(), m.height());
  const Eigen::Vector2d lo = m.origin() + Eigen::Vector2d(cells.x, cells.y) * m.resolution();
  const double w = cells.width * m.resolution(), h = cells.height * m.resolution();
  std::vector<Eigen::Vector2d> corners;
  for (const Eigen::Vector2d& local : {lo, Eigen::Vector2d(lo + Eigen::Vector2d(w, 0)),
                                       Eigen::Vector2d(lo + Eigen::Vector2d(0, h)),
                                       Eigen::Vector2d(lo + Eigen::Vector2d(w, h))}) {
    corners.push_back(GridPose(placed) * local);
  }
  return corners;
}

// The map-frame axis-aligned box of Corners(placed, cells).
void CornersBounds(const PlacedLocalMap& placed, const cv::Rect& cells, Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
  *lo = Eigen::Vector2d(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
  *hi = -*lo;
  for (const auto& corner : Corners(placed, cells)) {
    *lo = lo->cwiseMin(corner);
    *hi = hi->cwiseMax(corner);
  }
}

}  // namespace

geometry::Pose2 GridPose(const PlacedLocalMap& placed) {
  return geometry::Compose(placed.anchor_pose, placed.map->frame_in_anchor());
}

void MapBounds(const PlacedLocalMap& placed, Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
  CornersBounds(placed, cv::Rect(), lo, hi);
}

bool KnownBounds(const PlacedLocalMap& placed, double margin, Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
  if (placed.map->known_bounds().empty()) return false;
  CornersBounds(placed, placed.map->known_bounds(), lo, hi);
  lo->array() -= margin;
  hi->array() += margin;
  return true;
}

void MapsBounds(const std::vector<PlacedLocalMap>& maps, Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
  *lo = Eigen::Vector2d(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
  *hi = -*lo;
  for (const PlacedLocalMap& placed : maps) {
    Eigen::Vector2d map_lo, map_hi;
    MapBounds(placed, &map_lo, &map_hi);
    *lo = lo->cwiseMin(map_lo);
    *hi = hi->cwiseMax(map_hi);
  }
}

std::vector<std::vector<size_t>> OverlappingGroups(const std::vector<PlacedLocalMap>& maps, double margin) {
  const size_t n = maps.size();
  std::vector<Eigen::Vector2d> lo(n), hi(n);
  for (size_t i = 0; i < n; ++i) {
    // A map never written holds no cell: its whole grid places it (with the maps there, or alone).
    if (!KnownBounds(maps[i], margin / 2.0, &lo[i], &hi[i])) MapBounds(maps[i], &lo[i], &hi[i]);
  }
  std::vector<size_t> parent(n);
  for (size_t i = 0; i < n; ++i) parent[i] = i;
  auto find = [&](size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::vector<size_t> by_x(n);
  for (size_t i = 0; i < n; ++i) by_x[i] = i;
  std::sort(by_x.begin(), by_x.end(), [&](size_t a, size_t b) { return lo[a].x() < lo[b].x(); });
  for (size_t a = 0; a < n; ++a) {
    const size_t i = by_x[a];
    for (size_t b = a + 1; b < n && lo[by_x[b]].x() <= hi[i].x(); ++b) {
      const size_t j = by_x[b];
      if (lo[j].y() <= hi[i].y() && lo[i].y() <= hi[j].y()) parent[find(i)] = find(j);
    }
  }
  std::vector<std::vector<size_t>> groups;
  std::vector<long> group_of_root(n, -1);
  for (size_t i = 0; i < n; ++i) {
    const size_t root = find(i);
    if (group_of_root[root] < 0) {
      group_of_root[root] = static_cast<long>(groups.size());
      groups.emplace_back();
    }
    groups[static_cast<size_t>(group_of_root[root])].push_back(i);
  }
  return groups;
}

namespace {

// The raster Render fits to `maps` (non-empty): the union of their known boxes, two cells wider on
// each side than MapRoi's box of one, its origin on the render lattice.
void FittedRaster(const std::vector<PlacedLocalMap>& maps, double resolution, Eigen::Vector2d* origin, cv::Size* size) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::max()), hi = -lo;
  bool known = false;
  for (const PlacedLocalMap& placed : maps) {
    Eigen::Vector2d map_lo, map_hi;
    if (!KnownBounds(placed, 2.0 * resolution, &map_lo, &map_hi)) continue;
    lo = lo.cwiseMin(map_lo);
    hi = hi.cwiseMax(map_hi);
    known = true;
  }
  if (!known) MapsBounds(maps, &lo, &hi);  // no cell known: their whole grids, all unknown
  *origin = LatticeFloor(lo, resolution);
  *size = cv::Size(static_cast<int>(std::ceil((hi.x() - origin->x()) / resolution)),
                   static_cast<int>(std::ceil((hi.y() - origin->y()) / resolution)));
}

}  // namespace

std::vector<GroupRender> RenderGroups(const std::vector<PlacedLocalMap>& maps, double resolution,
                                      Combination combination, std::vector<Rasterized>* rasters) {
  std::vector<GroupRender> out;
  if (rasters != nullptr) rasters->assign(maps.size(), Rasterized());
  for (auto& group : OverlappingGroups(maps, 2.0 * resolution)) {
    std::vector<PlacedLocalMap> members;
    for (size_t i : group) members.push_back(maps[i]);
    if (rasters == nullptr) {
      out.push_back({std::move(group), Render(members, resolution, combination)});
      continue;
    }
    // The render of RenderInto, summed from rasters that are kept (each group within the limit;
    // Render checks its own).
    CheckMapCount(group.size());
    Eigen::Vector2d origin;
    cv::Size size;
    FittedRaster(members, resolution, &origin, &size);
    RenderedGrid grid = RenderInto({}, origin, resolution, size, combination);
    const cv::Rect bounds(0, 0, size.width, size.height);
    for (size_t i : group) {
      (*rasters)[i] = Rasterize(maps[i], origin, resolution, bounds, combination == Combination::kNewest);
      Accumulate((*rasters)[i], +1, &grid);
    }
    out.push_back({std::move(group), std::move(grid)});
  }
  return out;
}

Eigen::Vector2d LatticeFloor(const Eigen::Vector2d& point, double resolution) {
  return (point / resolution).array().floor().matrix() * resolution;
}

namespace {

// {c : lo ≤ x0 + c·d ≤ hi} as [*from, *to] (empty when *from > *to), in exact integer arithmetic.
int64_t FloorDiv(int64_t a, int64_t b) { return a / b - ((a % b != 0) && ((a < 0) != (b < 0))); }
int64_t CeilDiv(int64_t a, int64_t b) { return -FloorDiv(-a, b); }
void SolveSpan(int64_t x0, int64_t d, int64_t lo, int64_t hi, int64_t* from, int64_t* to) {
  if (d == 0) {
    if (x0 < lo || x0 > hi) *from = *to + 1;
    return;
  }
  if (d > 0) {
    *from = std::max(*from, CeilDiv(lo - x0, d));
    *to = std::min(*to, FloorDiv(hi - x0, d));
  } else {
    *from = std::max(*from, CeilDiv(hi - x0, d));
    *to = std::min(*to, FloorDiv(lo - x0, d));
  }
}

// The global cells of the bounding box of a placed map's known rectangle (the cells it can
// contribute to), inside `bounds`; empty for a map never written.
cv::Rect MapRoi(const PlacedLocalMap& placed, const Eigen::Vector2d& origin, double resolution, const cv::Rect& bounds) {
  if (placed.map->known_bounds().empty()) return cv::Rect();
  Eigen::Vector2d lo, hi;
  CornersBounds(placed, placed.map->known_bounds(), &lo, &hi);
  const int c0 = static_cast<int>(std::floor((lo.x() - origin.x()) / resolution));
  const int r0 = static_cast<int>(std::floor((lo.y() - origin.y()) / resolution));
  const int c1 = static_cast<int>(std::ceil((hi.x() - origin.x()) / resolution));
  const int r1 = static_cast<int>(std::ceil((hi.y() - origin.y()) / resolution));
  // One cell of margin: the fixed-point samples may stray up to ~0.01 cell from the exact centres
  // (dx rounded, summed over a row), so a cell just outside this box in exact arithmetic can still
  // sample a known cell; the spans below clip exactly, in the samples' own arithmetic.
  return cv::Rect(c0 - 1, r0 - 1, c1 - c0 + 2, r1 - r0 + 2) & bounds;
}

// The least log-odds units a map reads as occupied and the greatest it reads as free, with the
// same float comparison as LocalMap::State, so that a rendered cell has the map's own state.
int OccupiedFrom(const LocalMap& map) {
  const float threshold = map.options().ray.occupied_threshold;
  int u = static_cast<int>(std::floor(threshold / LocalMap::kLogOddsPerUnit)) - 1;
  while (!(static_cast<float>(u) * LocalMap::kLogOddsPerUnit > threshold)) ++u;
  return u;
}
int FreeUpTo(const LocalMap& map) {
  const float threshold = map.options().ray.free_threshold;
  int u = static_cast<int>(std::ceil(threshold / LocalMap::kLogOddsPerUnit)) + 1;
  while (!(static_cast<float>(u) * LocalMap::kLogOddsPerUnit < threshold)) --u;
  return u;
}

// Visits the global cells inside `bounds` whose nearest-neighbour sample falls inside the local
// map's known rectangle (outside it every cell is unknown), a row's span at a time:
// span(row, from, to, units, sessions) with units[c - from] the log-odds units sampled for column
// c ∈ [from, to], and sessions[c - from] the cell sessions there (nullptr unless `with_sessions`). The inverse affine map runs in 16.16 fixed point and each row's span of columns
// is solved exactly, so only the cells that sample the known rectangle are touched, with no test
// per cell. The samples are gathered into a buffer first, so the caller's pass over a span is a
// plain loop over contiguous arrays that the compiler vectorizes.
constexpr int kFractionBits = 16;
template <typename Span>
cv::Rect ForEachCoveredSpan(const PlacedLocalMap& placed, const Eigen::Vector2d& origin, double resolution,
                            const cv::Rect& bounds, bool with_sessions, Span span) {
  const LocalMap& m = *placed.map;
  const cv::Rect roi = MapRoi(placed, origin, resolution, bounds);
  if (roi.empty()) return roi;
  // Global cell (c, r) → continuous local cell: centre p = origin + (c + ½, r + ½) · res,
  // q = anchor⁻¹ p, l = (q − local origin) / local res; the nearest cell is floor(l).
  // The fixed-point values are computed for absolute lattice indices (cells counted from the map
  // frame's origin), so that renders on rasters with different origins sample identically.
  const geometry::Pose2 inverse = geometry::Inverse(GridPose(placed));
  const Eigen::Matrix2d a = inverse.rotation() * (resolution / m.resolution());
  const int64_t origin_col = std::llround(origin.x() / resolution), origin_row = std::llround(origin.y() / resolution);
  const Eigen::Vector2d residual = origin - Eigen::Vector2d(origin_col * resolution, origin_row * resolution);
  const Eigen::Vector2d b =
      (inverse * (residual + Eigen::Vector2d(0.5 * resolution, 0.5 * resolution)) - m.origin()) / m.resolution();
  const double scale = static_cast<double>(int64_t{1} << kFractionBits);
  const int64_t dx = std::llround(a(0, 0) * scale), dy = std::llround(a(1, 0) * scale);
  // Only the samples inside the map's known rectangle: every cell outside it is unknown, and an
  // unknown sample adds to neither count (a map's border of never-seen cells costs nothing).
  const cv::Rect known = m.known_bounds();
  if (known.empty()) return roi;
  const int64_t min_x = static_cast<int64_t>(known.x) << kFractionBits;
  const int64_t min_y = static_cast<int64_t>(known.y) << kFractionBits;
  const int64_t max_x = (static_cast<int64_t>(known.x + known.width) << kFractionBits) - 1;
  const int64_t max_y = (static_cast<int64_t>(known.y + known.height) << kFractionBits) - 1;
  // The known rectangle's cells (decoded here for a packed map).
  const cv::Mat known_cells = m.KnownCells();
  const uint8_t* cells = known_cells.data;
  const size_t step = known_cells.step;
  const cv::Mat known_sessions = with_sessions ? m.KnownSessions() : cv::Mat();
  const int64_t stored_x = known.x, stored_y = known.y;
  // Each row starts from the exact value at the map's own first column (absolute, so the same in
  // every raster), so the rounding of dx adds up over the map's width only, not over the distance
  // from the map frame's origin (0.3 cell at 2 km otherwise).
  Eigen::Vector2d lo, hi;
  MapBounds(placed, &lo, &hi);
  const int64_t map_col = static_cast<int64_t>(std::floor(lo.x() / resolution));
  const int64_t start_col = map_col - origin_col;  // in raster columns, unclipped
  std::vector<int8_t> buffer(static_cast<size_t>(roi.width));  // a row's samples
  int8_t* const units = buffer.data();
  std::vector<uint16_t> session_buffer(with_sessions ? static_cast<size_t>(roi.width) : 0);
  uint16_t* const sessions = with_sessions ? session_buffer.data() : nullptr;
  for (int r = roi.y; r < roi.y + roi.height; ++r) {
    // l at raster column 0 of row r (extrapolated from the map's first column, in integers).
    const double row = static_cast<double>(r + origin_row), col = static_cast<double>(map_col);
    const int64_t x0 = std::llround((a(0, 0) * col + a(0, 1) * row + b.x()) * scale) - start_col * dx;
    const int64_t y0 = std::llround((a(1, 0) * col + a(1, 1) * row + b.y()) * scale) - start_col * dy;
    int64_t from = roi.x, to = roi.x + roi.width - 1;
    SolveSpan(x0, dx, min_x, max_x, &from, &to);
    SolveSpan(y0, dy, min_y, max_y, &from, &to);
    if (from > to) continue;
    const size_t n = static_cast<size_t>(to - from + 1);  // ≤ roi.width: from, to lie in the roi
    int64_t lx = x0 + from * dx, ly = y0 + from * dy;
    for (size_t i = 0; i < n; ++i, lx += dx, ly += dy) {
      units[i] = static_cast<int8_t>(cells[((ly >> kFractionBits) - stored_y) * step + ((lx >> kFractionBits) - stored_x)]);
    }
    if (with_sessions) {
      const auto* session_cells = reinterpret_cast<const uint16_t*>(known_sessions.data);
      const size_t session_step = known_sessions.step1();
      lx = x0 + from * dx, ly = y0 + from * dy;
      for (size_t i = 0; i < n; ++i, lx += dx, ly += dy) {
        sessions[i] = session_cells[((ly >> kFractionBits) - stored_y) * session_step + ((lx >> kFractionBits) - stored_x)];
      }
    }
    span(r, static_cast<int>(from), static_cast<int>(to), units, sessions);
  }
  return roi;
}

}  // namespace

Rasterized Rasterize(const PlacedLocalMap& placed, const Eigen::Vector2d& origin, double resolution,
                     const cv::Rect& bounds, bool with_sessions) {
  Rasterized out;
  out.roi = MapRoi(placed, origin, resolution, bounds);
  if (out.roi.empty()) return out;
  out.states = cv::Mat(out.roi.size(), CV_8U, cv::Scalar(0));
  if (with_sessions) out.sessions = cv::Mat(out.roi.size(), CV_16U, cv::Scalar(0));
  const int occupied_from = OccupiedFrom(*placed.map), free_up_to = FreeUpTo(*placed.map);
  const cv::Point corner = out.roi.tl();
  ForEachCoveredSpan(placed, origin, resolution, bounds, with_sessions,
                     [&](int r, int from, int to, const int8_t* units, const uint16_t* sessions) {
    uint8_t* row = out.states.ptr<uint8_t>(r - corner.y) + (from - corner.x);
    for (int i = 0; i <= to - from; ++i) {
      row[i] = static_cast<uint8_t>(2 * (units[i] >= occupied_from) + (units[i] <= free_up_to));
    }
    if (sessions) std::copy(sessions, sessions + (to - from + 1), out.sessions.ptr<uint16_t>(r - corner.y) + (from - corner.x));
  });
  return out;
}

namespace {

// Combination::kNewest (seed 000 Eq. 5, c = the newest evidence; ours): one map's evidence
// (state 1 free or 2 occupied, of `session`) added to a cell's counts. Newer than the cell's
// newest resets it, as new adds to it, older counts in s only.
inline void AddNewest(uint8_t state, uint16_t session, uint16_t* occupied, uint16_t* free, uint16_t* newest,
                      uint16_t* older) {
  if (*occupied + *free == 0 || session > *newest) {
    *older = static_cast<uint16_t>(*older + *occupied + *free);
    *occupied = *free = 0;
    *newest = session;
  } else if (session < *newest) {
    ++*older;
    return;
  }
  *occupied = static_cast<uint16_t>(*occupied + (state == 2));
  *free = static_cast<uint16_t>(*free + (state == 1));
}

// Adds the cells of `raster` inside `clip` (a part of its roi) to the grid's counts.
void AddInside(const Rasterized& raster, const cv::Rect& clip, RenderedGrid* grid) {
  if (clip.empty()) return;
  const cv::Rect local = clip - raster.roi.tl();
  if (grid->combination == Combination::kAnyOccupied) {
    const cv::Mat states = raster.states(local);
    cv::Mat occupied = grid->occupied(clip), free = grid->free(clip);
    cv::add(occupied, cv::Scalar(1), occupied, states == 2);
    cv::add(free, cv::Scalar(1), free, states == 1);
    return;
  }
  if (raster.sessions.empty()) throw std::logic_error("renderer: the newest-evidence render needs rasters with sessions");
  for (int r = 0; r < clip.height; ++r) {
    const uint8_t* states = raster.states.ptr<uint8_t>(local.y + r) + local.x;
    const uint16_t* sessions = raster.sessions.ptr<uint16_t>(local.y + r) + local.x;
    uint16_t* occupied = grid->occupied.ptr<uint16_t>(clip.y + r) + clip.x;
    uint16_t* free = grid->free.ptr<uint16_t>(clip.y + r) + clip.x;
    uint16_t* newest = grid->newest.ptr<uint16_t>(clip.y + r) + clip.x;
    uint16_t* older = grid->older.ptr<uint16_t>(clip.y + r) + clip.x;
    for (int c = 0; c < clip.width; ++c) {
      if (states[c] != 0) AddNewest(states[c], sessions[c], occupied + c, free + c, newest + c, older + c);
    }
  }
}

}  // namespace

void Accumulate(const Rasterized& raster, int sign, RenderedGrid* grid) {
  if (raster.roi.empty()) return;
  if (sign > 0) return AddInside(raster, raster.roi, grid);
  if (grid->combination == Combination::kNewest) {
    throw std::logic_error("renderer: a map cannot be subtracted from a newest-evidence render (Recombine its cells)");
  }
  cv::Mat occupied = grid->occupied(raster.roi), free = grid->free(raster.roi);
  cv::subtract(occupied, cv::Scalar(1), occupied, raster.states == 2);
  cv::subtract(free, cv::Scalar(1), free, raster.states == 1);
}

// Eq. 5's c over `region` again, from the rasters alone.
void Recombine(const std::vector<const Rasterized*>& rasters, const cv::Rect& region, RenderedGrid* grid) {
  const cv::Rect clipped = region & cv::Rect(0, 0, grid->width(), grid->height());
  if (clipped.empty()) return;
  for (cv::Mat* counts : {&grid->occupied, &grid->free, &grid->newest, &grid->older}) {
    if (!counts->empty()) (*counts)(clipped).setTo(cv::Scalar(0));
  }
  for (const Rasterized* raster : rasters) AddInside(*raster, raster->roi & clipped, grid);
}

// Eq. 5's c of the render without one map, for Alg. 1 line 8's incremental check.
void Remove(const Rasterized& raster, const std::vector<const Rasterized*>& others, RenderedGrid* grid) {
  if (raster.roi.empty()) return;
  if (grid->combination == Combination::kAnyOccupied) return Accumulate(raster, -1, grid);
  if (raster.sessions.empty()) throw std::logic_error("renderer: the newest-evidence render needs rasters with sessions");
  // Subtract where it can; keep the cells where the map alone held the newest evidence.
  std::vector<cv::Point> alone;
  const cv::Rect roi = raster.roi;
  for (int r = 0; r < roi.height; ++r) {
    const uint8_t* states = raster.states.ptr<uint8_t>(r);
    const uint16_t* sessions = raster.sessions.ptr<uint16_t>(r);
    uint16_t* occupied = grid->occupied.ptr<uint16_t>(roi.y + r) + roi.x;
    uint16_t* free = grid->free.ptr<uint16_t>(roi.y + r) + roi.x;
    const uint16_t* newest = grid->newest.ptr<uint16_t>(roi.y + r) + roi.x;
    uint16_t* older = grid->older.ptr<uint16_t>(roi.y + r) + roi.x;
    for (int c = 0; c < roi.width; ++c) {
      if (states[c] == 0) continue;
      if (sessions[c] < newest[c]) {
        --older[c];
      } else if (occupied[c] + free[c] > 1) {
        occupied[c] = static_cast<uint16_t>(occupied[c] - (states[c] == 2));
        free[c] = static_cast<uint16_t>(free[c] - (states[c] == 1));
      } else if (older[c] == 0) {
        occupied[c] = free[c] = 0;  // no other map there: unknown
      } else {
        alone.emplace_back(roi.x + c, roi.y + r);
      }
    }
  }
  if (alone.empty()) return;
  // Those cells from the others alone: reset, then each other map's evidence there added in turn.
  for (const cv::Point& p : alone) {
    grid->occupied.at<uint16_t>(p) = grid->free.at<uint16_t>(p) = 0;
    grid->newest.at<uint16_t>(p) = grid->older.at<uint16_t>(p) = 0;
  }
  // `alone` runs row by row (y, then x): each other map reads only the lone cells of its rows,
  // found by binary search, not all of them.
  const auto row_before = [](const cv::Point& p, int y) { return p.y < y; };
  for (const Rasterized* other : others) {
    if ((other->roi & roi).empty()) continue;
    const auto from = std::lower_bound(alone.begin(), alone.end(), other->roi.y, row_before);
    const auto to = std::lower_bound(from, alone.end(), other->roi.y + other->roi.height, row_before);
    for (auto it = from; it != to; ++it) {
      const cv::Point& p = *it;
      if (p.x < other->roi.x || p.x >= other->roi.x + other->roi.width) continue;
      const cv::Point local = p - other->roi.tl();
      const uint8_t state = other->states.at<uint8_t>(local);
      if (state == 0) continue;
      AddNewest(state, other->sessions.at<uint16_t>(local), &grid->occupied.at<uint16_t>(p), &grid->free.at<uint16_t>(p),
                &grid->newest.at<uint16_t>(p), &grid->older.at<uint16_t>(p));
    }
  }
}

RenderedGrid RenderedGrid::Region(const cv::Rect& rect) const {
  RenderedGrid view = *this;
  view.origin = origin + Eigen::Vector2d(rect.x, rect.y) * resolution;
  for (cv::Mat* counts : {&view.occupied, &view.free, &view.newest, &view.older}) {
    if (!counts->empty()) *counts = (*counts)(rect);
  }
  return view;
}

// The combination function c of seed 000 Eq. 5 (our choice, renderer.h: any occupied wins).
grid::CellState RenderedGrid::StateOf(int occupied_maps, int free_maps) {
  if (occupied_maps > 0) return grid::CellState::kOccupied;
  if (free_maps > 0) return grid::CellState::kFree;
  return grid::CellState::kUnknown;
}

cv::Mat RenderedGrid::OccupiedMask() const { return occupied > 0; }
cv::Mat RenderedGrid::FreeMask() const { return (free > 0) & (occupied == 0); }

size_t RenderedGrid::CountCells(grid::CellState state) const {
  if (occupied.empty()) return 0;
  const size_t occupied = static_cast<size_t>(cv::countNonZero(OccupiedMask()));
  const size_t free = static_cast<size_t>(cv::countNonZero(FreeMask()));
  if (state == grid::CellState::kOccupied) return occupied;
  if (state == grid::CellState::kFree) return free;
  return this->occupied.total() - occupied - free;
}

std::vector<int8_t> RenderedGrid::ToOccupancyData() const {
  cv::Mat data(occupied.size(), CV_8S, cv::Scalar(-1));
  data.setTo(cv::Scalar(0), FreeMask());
  data.setTo(cv::Scalar(100), OccupiedMask());
  return std::vector<int8_t>(data.begin<int8_t>(), data.end<int8_t>());
}

cv::Mat RenderedGrid::ToImage() const {
  cv::Mat image(occupied.size(), CV_8U, cv::Scalar(205));
  image.setTo(cv::Scalar(254), FreeMask());
  image.setTo(cv::Scalar(0), OccupiedMask());
  cv::flip(image, image, 0);
  return image;
}

void CheckMapCount(size_t maps) {
  if (maps > kMaxMapsPerRender) {
    throw std::length_error("renderer: " + std::to_string(maps) + " local maps in one render, more than its 16-bit counts hold (" +
                            std::to_string(kMaxMapsPerRender) + "); prune them first");
  }
}

RenderedGrid Render(const std::vector<PlacedLocalMap>& maps, double resolution, Combination combination) {
  if (maps.empty()) return RenderInto(maps, Eigen::Vector2d::Zero(), resolution, cv::Size(0, 0), combination);
  Eigen::Vector2d origin;
  cv::Size size;
  FittedRaster(maps, resolution, &origin, &size);
  return RenderInto(maps, origin, resolution, size, combination);
}

// The global grid G of seed 000 Eq. 5-6: every map's cells at its anchor, combined per cell.
RenderedGrid RenderInto(const std::vector<PlacedLocalMap>& maps, const Eigen::Vector2d& origin, double resolution,
                        const cv::Size& size, Combination combination) {
  CheckMapCount(maps.size());
  RenderedGrid out;
  out.origin = origin;
  out.resolution = resolution;
  out.combination = combination;
  out.occupied = cv::Mat(size, CV_16U, cv::Scalar(0));
  out.free = cv::Mat(size, CV_16U, cv::Scalar(0));
  const cv::Rect bounds(0, 0, size.width, size.height);
  if (combination == Combination::kNewest) {
    out.newest = cv::Mat(size, CV_16U, cv::Scalar(0));
    out.older = cv::Mat(size, CV_16U, cv::Scalar(0));
    for (const PlacedLocalMap& placed : maps) Accumulate(Rasterize(placed, origin, resolution, bounds, true), +1, &out);
    return out;
  }
  // One pass per map straight into the counts (no intermediate raster).
  for (const PlacedLocalMap& placed : maps) {
    const int occupied_from = OccupiedFrom(*placed.map), free_up_to = FreeUpTo(*placed.map);
    ForEachCoveredSpan(placed, origin, resolution, bounds, false, [&](int r, int from, int to, const int8_t* units, const uint16_t*) {
      uint16_t* __restrict occupied = out.occupied.ptr<uint16_t>(r) + from;
      uint16_t* __restrict free = out.free.ptr<uint16_t>(r) + from;
      for (int i = 0; i <= to - from; ++i) {
        occupied[i] += static_cast<uint16_t>(units[i] >= occupied_from);
        free[i] += static_cast<uint16_t>(units[i] <= free_up_to);
      }
    });
  }
  return out;
}

}  // namespace local_maps
}  // namespace lifelong_mapping
