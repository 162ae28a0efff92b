// MapAsSeeded(): the pieces swept between poses are rasterised row by row onto one byte per
// cell (free, intended, swept count 0..2, and the visited edges of the polygon tracing), so
// the cost stays linear and no polygon overlay of a million pieces is ever built (a
// Boost.Geometry union of so many near-coincident strips is slow and, see coverage.h, not
// reliable). The polygons are traced from the cells at the end.
#include "engine/as_seeded.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "bg.h"

namespace furrow {

namespace {

// The bits of a cell's state byte.
constexpr uint8_t kFree = 1;
constexpr uint8_t kIntended = 2;
constexpr int kCountShift = 2;  // two bits: swept by 0, 1 or at least 2 stretches
constexpr uint8_t kCountMask = 3 << kCountShift;
constexpr int kVisitedShift = 4;  // four bits: the traced boundary edges the cell owns

int SweptCount(uint8_t state) {
  return (state & kCountMask) >> kCountShift;
}

// A point in grid units: u along the rows, v across them, cell (i, j) spanning
// [i, i + 1] x [j, j + 1].
struct GridPoint {
  double u, v;
};

// The grid: the free area's bounding box in the frame turned by the grid angle.
class Grid {
 public:
  Grid(const MultiPolygon& free_area, const AsSeededParams& params)
      : angle_(params.grid_angle_rad) {
    double u0 = std::numeric_limits<double>::infinity(), v0 = u0, u1 = -u0, v1 = -u0;
    for (const Polygon& polygon : free_area) {
      for (const Vec2& p : polygon.outer) {
        const Vec2 q = Rotate(p, -angle_);
        u0 = std::min(u0, q.x()), v0 = std::min(v0, q.y());
        u1 = std::max(u1, q.x()), v1 = std::max(v1, q.y());
      }
    }
    origin_ = Vec2(u0, v0);
    resolution_m_ = params.resolution_m;
    // Coarser until the cells fit the budget (each pass grows the cells by the excess).
    for (;;) {
      width_ = std::max(1.0, std::ceil((u1 - u0) / resolution_m_));
      height_ = std::max(1.0, std::ceil((v1 - v0) / resolution_m_));
      const double cells = width_ * height_;
      if (cells <= params.max_cells) break;
      resolution_m_ *= std::max(1.0 + 1e-9, std::sqrt(cells / params.max_cells));
    }
  }

  int width() const { return static_cast<int>(width_); }
  int height() const { return static_cast<int>(height_); }
  size_t cells() const { return static_cast<size_t>(width_ * height_); }
  double resolution_m() const { return resolution_m_; }
  double cell_area_m2() const { return resolution_m_ * resolution_m_; }

  GridPoint ToGrid(const Vec2& p) const {
    const Vec2 q = (Rotate(p, -angle_) - origin_) / resolution_m_;
    return {q.x(), q.y()};
  }
  Vec2 ToField(double u, double v) const {
    return Rotate(origin_ + Vec2(u, v) * resolution_m_, angle_);
  }

 private:
  double angle_;
  Vec2 origin_ = Vec2::Zero();
  double resolution_m_ = 0;
  double width_ = 1, height_ = 1;
};

// The cells whose centres lie in [lo, hi) along a row: a half-open rule, so that two pieces
// sharing an edge never both claim a cell on it.
std::pair<int, int> CellRange(double lo, double hi, int limit) {
  const int i0 = std::max(0, static_cast<int>(std::ceil(lo - 0.5)));
  const int i1 = std::min(limit, static_cast<int>(std::ceil(hi - 0.5)));
  return {i0, i1};  // cells i0 .. i1 - 1
}

// Where the segment a-b crosses the line v = vc, the same for (a, b) and (b, a).
double CrossingU(GridPoint a, GridPoint b, double vc) {
  if (a.v > b.v) std::swap(a, b);
  return a.u + (vc - a.v) * (b.u - a.u) / (b.v - a.v);
}

// Calls emit(row, i0, i1) with the cells i0 .. i1 - 1 of each row whose centre lies in the
// convex hull of the four points (the crossings of all six pairs bound the hull's chord).
template <typename Emit>
void ConvexRowSpans(const std::array<GridPoint, 4>& p, int width, int height, Emit&& emit) {
  double vmin = p[0].v, vmax = p[0].v;
  for (const GridPoint& q : p) vmin = std::min(vmin, q.v), vmax = std::max(vmax, q.v);
  const int j0 = std::max(0, static_cast<int>(std::ceil(vmin - 0.5)));
  const int j1 = std::min(height, static_cast<int>(std::ceil(vmax - 0.5)));
  for (int j = j0; j < j1; ++j) {
    const double vc = j + 0.5;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int a = 0; a < 4; ++a) {
      if (p[a].v == vc) lo = std::min(lo, p[a].u), hi = std::max(hi, p[a].u);
      for (int b = a + 1; b < 4; ++b) {
        if ((p[a].v < vc) != (p[b].v < vc) && p[a].v != vc && p[b].v != vc) {
          const double u = CrossingU(p[a], p[b], vc);
          lo = std::min(lo, u), hi = std::max(hi, u);
        }
      }
    }
    if (!(lo <= hi)) continue;
    const auto [i0, i1] = CellRange(lo, hi, width);
    if (i0 < i1) emit(j, i0, i1);
  }
}

// The row spans of one stretch, merged while the pieces that follow each other overlap or
// abut, so that a stretch sweeps each cell once there; a span that no longer touches the
// row's open span is handed on (apply(row, i0, i1)) and replaced.
class StretchSpans {
 public:
  explicit StretchSpans(int height) : lo_(height, 0), hi_(height, 0) {}

  template <typename Apply>
  void Add(int row, int i0, int i1, Apply&& apply) {
    if (lo_[row] < hi_[row]) {
      if (i0 <= hi_[row] && i1 >= lo_[row]) {
        lo_[row] = std::min(lo_[row], i0), hi_[row] = std::max(hi_[row], i1);
        return;
      }
      apply(row, lo_[row], hi_[row]);
    } else {
      open_rows_.push_back(row);
    }
    lo_[row] = i0, hi_[row] = i1;
  }

  template <typename Apply>
  void Flush(Apply&& apply) {
    for (int row : open_rows_) {
      apply(row, lo_[row], hi_[row]);
      lo_[row] = hi_[row] = 0;
    }
    open_rows_.clear();
  }

 private:
  std::vector<int> lo_, hi_;  // the open span of each row, empty when lo == hi
  std::vector<int> open_rows_;
};

bool FinitePose(const Pose2D& p) {
  return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.theta_rad);
}

// Sweeps the stretches of `poses` (see the contract), handing each stretch's merged spans to
// apply(row, i0, i1).
template <typename Apply>
void SweepStretches(const std::vector<SeedingPose>& poses, const Grid& grid,
                    const AsSeededParams& params, Apply&& apply) {
  StretchSpans spans(grid.height());
  auto add = [&](int row, int i0, int i1) { spans.Add(row, i0, i1, apply); };
  const double half_width_m = params.tool_width_m / 2;
  const SeedingPose* previous = nullptr;
  std::array<GridPoint, 2> previous_ends{};
  for (const SeedingPose& p : poses) {
    if (!FinitePose(p.pose)) {
      spans.Flush(apply);
      previous = nullptr;
      continue;
    }
    const Vec2 centre = p.pose.position();
    const Vec2 left = half_width_m * Vec2(-std::sin(p.pose.theta_rad), std::cos(p.pose.theta_rad));
    const std::array<GridPoint, 2> ends = {grid.ToGrid(centre + left), grid.ToGrid(centre - left)};
    const bool swept = previous != nullptr && p.tool_down &&
                       (centre - previous->pose.position()).norm() <= params.max_step_m;
    if (swept) {
      ConvexRowSpans({previous_ends[0], previous_ends[1], ends[1], ends[0]}, grid.width(),
                     grid.height(), add);
    } else {
      spans.Flush(apply);
    }
    previous = &p;
    previous_ends = ends;
  }
  spans.Flush(apply);
}

// Marks the cells whose centres lie inside the polygons (even-odd over all rings).
void MarkFree(const MultiPolygon& free_area, const Grid& grid, std::vector<uint8_t>* state) {
  std::vector<std::vector<double>> crossings(grid.height());
  auto add_ring = [&](const Ring& ring) {
    for (size_t k = 0; k < ring.size(); ++k) {
      const GridPoint a = grid.ToGrid(ring[k]), b = grid.ToGrid(ring[(k + 1) % ring.size()]);
      const int j0 = std::max(0, static_cast<int>(std::ceil(std::min(a.v, b.v) - 0.5)));
      const int j1 = std::min(grid.height(), static_cast<int>(std::ceil(std::max(a.v, b.v) - 0.5)));
      for (int j = j0; j < j1; ++j) crossings[j].push_back(CrossingU(a, b, j + 0.5));
    }
  };
  for (const Polygon& polygon : free_area) {
    add_ring(polygon.outer);
    for (const Ring& hole : polygon.holes) add_ring(hole);
  }
  for (int j = 0; j < grid.height(); ++j) {
    std::vector<double>& row = crossings[j];
    std::sort(row.begin(), row.end());
    for (size_t k = 0; k + 1 < row.size(); k += 2) {
      const auto [i0, i1] = CellRange(row[k], row[k + 1], grid.width());
      for (int i = i0; i < i1; ++i) (*state)[static_cast<size_t>(j) * grid.width() + i] |= kFree;
    }
  }
}

// The areas, as function objects so that the tracer's cell tests inline.
struct IsMissed {
  bool operator()(uint8_t s) const { return (s & kFree) && (s & kIntended) && SweptCount(s) == 0; }
};
struct IsSeeded {
  bool operator()(uint8_t s) const { return (s & kFree) && SweptCount(s) >= 1; }
};
struct IsSeededTwice {
  bool operator()(uint8_t s) const { return (s & kFree) && SweptCount(s) >= 2; }
};

// ---- Polygons from cells ---------------------------------------------------------------------
//
// Each boundary edge between a cell of the area and one outside it is walked with the area on
// its left, so outer rings run counter-clockwise and holes clockwise; at a vertex where two
// area cells touch only at the corner the walk turns left, keeping them apart.

struct LatticeRing {
  std::vector<std::array<int, 2>> vertices;  // corners only
  int64_t area2 = 0;                         // twice the signed area, in cells
  std::array<int, 2> owner{};                // an area cell beside the ring
};

// Direction d: 0 east, 1 north, 2 west, 3 south. The cells left and right of the edge that
// leaves vertex (x, y) in direction d are (x, y) plus these offsets.
constexpr int kStepX[4] = {1, 0, -1, 0}, kStepY[4] = {0, 1, 0, -1};
constexpr int kLeftX[4] = {0, -1, -1, 0}, kLeftY[4] = {0, 0, -1, -1};
constexpr int kRightX[4] = {0, 0, -1, -1}, kRightY[4] = {-1, 0, 0, -1};
// The vertex at which the edge a cell owns (the area on its left) in direction d starts.
constexpr int kOwnedStartX[4] = {0, 1, 1, 0}, kOwnedStartY[4] = {0, 0, 1, 1};

template <typename InArea>
class RingTracer {
 public:
  RingTracer(std::vector<uint8_t>* state, int width, int height, InArea in_area)
      : state_(*state), width_(width), height_(height), in_area_(in_area) {}

  std::vector<LatticeRing> TraceAll() {
    for (uint8_t& s : state_) s &= (1 << kVisitedShift) - 1;
    std::vector<LatticeRing> rings;
    for (int j = 0; j < height_; ++j) {
      const uint8_t* row = &state_[static_cast<size_t>(j) * width_];
      for (int i = 0; i < width_; ++i) {
        if (!in_area_(row[i])) continue;
        // Interior cells (the area on all four sides) own no boundary edge.
        if (i > 0 && i + 1 < width_ && j > 0 && j + 1 < height_ && in_area_(row[i - 1]) &&
            in_area_(row[i + 1]) && in_area_(row[i - width_]) && in_area_(row[i + width_])) {
          continue;
        }
        for (int d = 0; d < 4; ++d) {
          const int x = i + kOwnedStartX[d], y = j + kOwnedStartY[d];
          if (Boundary(x, y, d) && !Visited(i, j, d)) rings.push_back(Trace(x, y, d));
        }
      }
    }
    return rings;
  }

 private:
  bool In(int i, int j) const {
    return i >= 0 && j >= 0 && i < width_ && j < height_ &&
           in_area_(state_[static_cast<size_t>(j) * width_ + i]);
  }
  bool Boundary(int x, int y, int d) const {
    return In(x + kLeftX[d], y + kLeftY[d]) && !In(x + kRightX[d], y + kRightY[d]);
  }
  uint8_t Bit(int d) const { return static_cast<uint8_t>(1 << (kVisitedShift + d)); }
  bool Visited(int i, int j, int d) const {
    return state_[static_cast<size_t>(j) * width_ + i] & Bit(d);
  }

  LatticeRing Trace(int x0, int y0, int d0) {
    LatticeRing ring;
    ring.owner = {x0 + kLeftX[d0], y0 + kLeftY[d0]};
    int x = x0, y = y0, d = d0, previous = -1;
    do {
      state_[static_cast<size_t>(y + kLeftY[d]) * width_ + (x + kLeftX[d])] |= Bit(d);
      if (d != previous) ring.vertices.push_back({x, y});
      previous = d;
      const int nx = x + kStepX[d], ny = y + kStepY[d];
      ring.area2 += static_cast<int64_t>(x) * ny - static_cast<int64_t>(nx) * y;
      x = nx, y = ny;
      for (int turn : {1, 0, 3}) {
        if (Boundary(x, y, (d + turn) & 3)) {
          d = (d + turn) & 3;
          break;
        }
      }
    } while (x != x0 || y != y0 || d != d0);
    if (previous == d0) ring.vertices.erase(ring.vertices.begin());  // not a corner
    return ring;
  }

  std::vector<uint8_t>& state_;
  int width_, height_;
  InArea in_area_;
};

// Whether the point lies inside the ring (a ray along +u; the point is a cell centre, never on
// a lattice edge).
bool Inside(const LatticeRing& ring, double px, double py) {
  bool inside = false;
  const auto& v = ring.vertices;
  for (size_t k = 0; k < v.size(); ++k) {
    const auto& a = v[k];
    const auto& b = v[(k + 1) % v.size()];
    if (a[0] != b[0] || a[0] < px) continue;  // only vertical edges right of the point
    if ((a[1] < py) != (b[1] < py)) inside = !inside;
  }
  return inside;
}

bgx::Ring FieldRing(const LatticeRing& ring, const Grid& grid) {
  bgx::Ring out;
  out.reserve(ring.vertices.size() + 1);
  for (const auto& v : ring.vertices) out.push_back(bgx::ToBg(grid.ToField(v[0], v[1])));
  out.push_back(out.front());
  bgx::Ring simplified;
  boost::geometry::simplify(out, simplified, grid.resolution_m() / 2);
  return simplified.size() >= 4 ? simplified : out;
}

// The area's cells as polygons: every hole goes to the smallest outer ring around a cell
// beside it, which is the outer ring of the cells it cuts out of.
template <typename InArea>
MultiPolygon AreaPolygons(std::vector<uint8_t>* state, const Grid& grid, InArea in_area) {
  std::vector<LatticeRing> rings =
      RingTracer<InArea>(state, grid.width(), grid.height(), in_area).TraceAll();
  std::vector<size_t> outers, holes;
  for (size_t k = 0; k < rings.size(); ++k) (rings[k].area2 > 0 ? outers : holes).push_back(k);
  std::sort(outers.begin(), outers.end(),
            [&](size_t a, size_t b) { return rings[a].area2 < rings[b].area2; });
  struct Box {
    int x0, y0, x1, y1;
  };
  std::vector<Box> boxes;
  for (size_t k : outers) {
    Box box{INT32_MAX, INT32_MAX, INT32_MIN, INT32_MIN};
    for (const auto& v : rings[k].vertices) {
      box = {std::min(box.x0, v[0]), std::min(box.y0, v[1]), std::max(box.x1, v[0]),
             std::max(box.y1, v[1])};
    }
    boxes.push_back(box);
  }
  std::vector<std::vector<size_t>> holes_of(outers.size());
  for (size_t h : holes) {
    const double px = rings[h].owner[0] + 0.5, py = rings[h].owner[1] + 0.5;
    for (size_t o = 0; o < outers.size(); ++o) {
      const Box& b = boxes[o];
      if (px < b.x0 || px > b.x1 || py < b.y0 || py > b.y1) continue;
      if (Inside(rings[outers[o]], px, py)) {
        holes_of[o].push_back(h);
        break;
      }
    }
  }
  MultiPolygon out;
  out.reserve(outers.size());
  for (size_t o = 0; o < outers.size(); ++o) {
    Polygon polygon;
    polygon.outer = bgx::FromBgRing(FieldRing(rings[outers[o]], grid));
    for (size_t h : holes_of[o])
      polygon.holes.push_back(bgx::FromBgRing(FieldRing(rings[h], grid)));
    out.push_back(std::move(polygon));
  }
  return out;
}

// The missed cell with the widest skip (see the contract), nullopt when none is missed.
std::optional<Skip> LargestSkip(const std::vector<uint8_t>& state, const Grid& grid) {
  const int width = grid.width(), height = grid.height();
  constexpr int kMaxRun = UINT16_MAX;
  // Runs across the rows: counted upwards, then the full run copied down from each run's top.
  std::vector<uint16_t> across(state.size(), 0);
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      const size_t c = static_cast<size_t>(j) * width + i;
      if (!IsMissed()(state[c])) continue;
      across[c] = j == 0 ? 1 : static_cast<uint16_t>(std::min(kMaxRun, across[c - width] + 1));
    }
  }
  for (int j = height - 2; j >= 0; --j) {
    for (int i = 0; i < width; ++i) {
      const size_t c = static_cast<size_t>(j) * width + i;
      if (across[c] > 0 && across[c + width] > 0) across[c] = across[c + width];
    }
  }
  int best = 0;
  size_t best_cell = 0;
  bool best_across = false;  // the narrower run is across the rows
  for (int j = 0; j < height; ++j) {
    const size_t row = static_cast<size_t>(j) * width;
    for (int i = 0; i < width;) {
      if (across[row + i] == 0) {
        ++i;
        continue;
      }
      int end = i;
      while (end < width && across[row + end] > 0) ++end;
      for (int k = i; k < end; ++k) {
        const int skip = std::min(end - i, static_cast<int>(across[row + k]));
        if (skip > best) best = skip, best_cell = row + k, best_across = skip < end - i;
      }
      i = end;
    }
  }
  if (best == 0) return std::nullopt;
  // Placed in the middle of the narrower run through the cell: on a skip's centre line.
  int i = static_cast<int>(best_cell % width), j = static_cast<int>(best_cell / width);
  const auto missed = [&](int a, int b) {
    return a >= 0 && b >= 0 && a < width && b < height &&
           IsMissed()(state[static_cast<size_t>(b) * width + a]);
  };
  double u = i + 0.5, v = j + 0.5;
  if (best_across) {
    while (missed(i, j - 1)) --j;
    v = j + best / 2.0;
  } else {
    while (missed(i - 1, j)) --i;
    u = i + best / 2.0;
  }
  return Skip{best * grid.resolution_m(), grid.ToField(u, v)};
}

Status CheckParams(const MultiPolygon& free_area, const AsSeededParams& params) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(params.tool_width_m))
    return Status::InvalidArgument("tool_width_m must be a positive number of metres");
  if (!positive(params.resolution_m))
    return Status::InvalidArgument("resolution_m must be a positive number of metres");
  if (!positive(params.max_step_m))
    return Status::InvalidArgument("max_step_m must be a positive number of metres");
  if (!positive(params.max_cells) || params.max_cells < 1)
    return Status::InvalidArgument("max_cells must be at least 1");
  if (!std::isfinite(params.grid_angle_rad))
    return Status::InvalidArgument("grid_angle_rad must be finite");
  for (const Polygon& polygon : free_area) {
    if (polygon.outer.size() >= 3) return Status::Ok();
  }
  return Status::InvalidArgument("the free area is empty");
}

}  // namespace

StatusOr<AsSeededMap> MapAsSeeded(const std::vector<SeedingPose>& poses,
                                  const MultiPolygon& free_area, const AsSeededParams& params,
                                  const std::vector<SeedingPose>& planned) {
  if (Status status = CheckParams(free_area, params); !status.ok()) return status;
  const Grid grid(free_area, params);
  const int width = grid.width();
  std::vector<uint8_t> state(grid.cells(), 0);
  MarkFree(free_area, grid, &state);

  SweepStretches(poses, grid, params, [&](int row, int i0, int i1) {
    uint8_t* cell = &state[static_cast<size_t>(row) * width];
    for (int i = i0; i < i1; ++i) {
      if (SweptCount(cell[i]) < 2) cell[i] += 1 << kCountShift;
    }
  });
  if (planned.empty()) {
    for (uint8_t& s : state) s |= (s & kFree) ? kIntended : 0;
  } else {
    SweepStretches(planned, grid, params, [&](int row, int i0, int i1) {
      uint8_t* cell = &state[static_cast<size_t>(row) * width];
      for (int i = i0; i < i1; ++i) cell[i] |= kIntended;
    });
  }

  AsSeededMap map;
  map.resolution_m = grid.resolution_m();
  size_t free = 0, intended = 0, seeded = 0, missed = 0, twice = 0;
  for (uint8_t s : state) {
    free += (s & kFree) != 0;
    intended += (s & kFree) && (s & kIntended);
    seeded += IsSeeded()(s);
    missed += IsMissed()(s);
    twice += IsSeededTwice()(s);
  }
  const double cell_m2 = grid.cell_area_m2();
  map.free_area_m2 = free * cell_m2;
  map.intended_area_m2 = intended * cell_m2;
  map.seeded_m2 = seeded * cell_m2;
  map.missed_m2 = missed * cell_m2;
  map.seeded_twice_m2 = twice * cell_m2;
  map.seeded = AreaPolygons(&state, grid, IsSeeded());
  map.missed = AreaPolygons(&state, grid, IsMissed());
  map.seeded_twice = AreaPolygons(&state, grid, IsSeededTwice());
  map.largest_skip = LargestSkip(state, grid);
  return map;
}

std::vector<SeedingPose> PlannedSeedingPoses(const Mission& mission) {
  std::vector<SeedingPose> poses;
  poses.reserve(mission.path.size());
  for (const PathSample& s : mission.path) {
    if (s.segment < 0 || s.segment >= static_cast<int>(mission.segments.size())) return {};
    poses.push_back({Pose2D{s.position.x(), s.position.y(), s.heading_rad},
                     IsToolDown(mission.segments[s.segment].type)});
  }
  return poses;
}

}  // namespace furrow
