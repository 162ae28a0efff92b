#include "engine/decomposition.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace furrow {

namespace {

constexpr double kEpsY = 1e-7;    // vertices closer than this in Y share a slab line
constexpr double kEpsLen = 1e-6;  // shorter overlaps are touching points, not shared cut lines

struct Edge {
  Vec2 low, high;  // low.y() <= high.y()
  double XAt(double y) const {
    const double dy = high.y() - low.y();
    if (dy < 1e-15) return low.x();
    const double t = std::clamp((y - low.y()) / dy, 0.0, 1.0);
    return low.x() + t * (high.x() - low.x());
  }
};

// The free space between two consecutive slab lines: a trapezoid.
struct Trapezoid {
  double y_low, y_high;
  double xl_low, xr_low, xl_high, xr_high;
  int cell = -1;
};

// A limit for a message, defined for any finite value (a cast to an integer is not).
std::string WholeNumber(double n) {
  char text[400];
  std::snprintf(text, sizeof text, "%.0f", n);
  return text;
}

Ring RotateRing(const Ring& ring, double angle_rad) {
  Ring out;
  out.reserve(ring.size());
  for (const Vec2& p : ring) out.push_back(Rotate(p, angle_rad));
  return out;
}

double Interpolate(const std::vector<SweepCell::Slice>& slices, double y, bool left) {
  if (slices.empty()) return 0;
  auto value = [left](const SweepCell::Slice& s) { return left ? s.x_left : s.x_right; };
  if (y <= slices.front().y) return value(slices.front());
  if (y >= slices.back().y) return value(slices.back());
  auto it = std::upper_bound(slices.begin(), slices.end(), y,
                             [](double v, const SweepCell::Slice& s) { return v < s.y; });
  const SweepCell::Slice& hi = *it;
  const SweepCell::Slice& lo = *(it - 1);
  const double t = (hi.y - lo.y) < 1e-15 ? 0 : (y - lo.y) / (hi.y - lo.y);
  return value(lo) + t * (value(hi) - value(lo));
}

}  // namespace

double SweepCell::XLeftAt(double y) const {
  return Interpolate(left_right, y, true);
}
double SweepCell::XRightAt(double y) const {
  return Interpolate(left_right, y, false);
}

double SweepCell::Area() const {
  double area = 0;
  for (size_t i = 1; i < left_right.size(); ++i) {
    const Slice& a = left_right[i - 1];
    const Slice& b = left_right[i];
    area += 0.5 * ((a.x_right - a.x_left) + (b.x_right - b.x_left)) * (b.y - a.y);
  }
  return area;
}

Ring SweepCell::Outline() const {
  Ring ring;
  auto push = [&ring](const Vec2& p) {
    if (ring.empty() || (ring.back() - p).norm() > 1e-9) ring.push_back(p);
  };
  for (const Slice& s : left_right) push({s.x_right, s.y});
  for (auto it = left_right.rbegin(); it != left_right.rend(); ++it) push({it->x_left, it->y});
  if (ring.size() > 1 && (ring.front() - ring.back()).norm() <= 1e-9) ring.pop_back();
  return ring;
}

StatusOr<Decomposition> DecomposeBounded(const ValidField& field, double sweep_angle_rad,
                                         double max_trapezoids) {
  Decomposition out;
  out.sweep_angle_rad = sweep_angle_rad;
  for (const Polygon& poly : field.free_space) {
    Polygon rotated;
    rotated.outer = RotateRing(poly.outer, -sweep_angle_rad);
    for (const Ring& hole : poly.holes) rotated.holes.push_back(RotateRing(hole, -sweep_angle_rad));
    out.free_space_sweep.push_back(std::move(rotated));
  }

  std::vector<Edge> edges;
  std::vector<double> ys;
  auto add_ring = [&](const Ring& ring) {
    for (size_t i = 0, n = ring.size(); i < n; ++i) {
      const Vec2& p = ring[i];
      const Vec2& q = ring[(i + 1) % n];
      ys.push_back(p.y());
      if (std::abs(p.y() - q.y()) > kEpsY) edges.push_back(p.y() < q.y() ? Edge{p, q} : Edge{q, p});
    }
  };
  for (const Polygon& poly : out.free_space_sweep) {
    add_ring(poly.outer);
    for (const Ring& hole : poly.holes) add_ring(hole);
  }
  std::sort(ys.begin(), ys.end());
  std::vector<double> lines;
  for (double y : ys) {
    if (lines.empty() || y - lines.back() > kEpsY) lines.push_back(y);
  }

  // The paper's cut lines start at each obstacle's lowest and highest vertices.
  std::vector<Vec2> cut_sources;
  for (const Ring& obstacle : field.field.obstacles) {
    const Ring r = RotateRing(obstacle, -sweep_angle_rad);
    double y_min = std::numeric_limits<double>::max(), y_max = -y_min;
    for (const Vec2& p : r) {
      y_min = std::min(y_min, p.y());
      y_max = std::max(y_max, p.y());
    }
    for (const Vec2& p : r) {
      if (p.y() - y_min < kEpsY || y_max - p.y() < kEpsY) cut_sources.push_back(p);
    }
  }

  std::sort(edges.begin(), edges.end(),
            [](const Edge& a, const Edge& b) { return a.low.y() < b.low.y(); });
  auto overlap = [](double a0, double a1, double b0, double b1) {
    return std::min(a1, b1) - std::max(a0, b0);
  };
  // Sorted by height: a lookup visits only the sources at that height.
  std::sort(cut_sources.begin(), cut_sources.end(),
            [](const Vec2& a, const Vec2& b) { return a.y() < b.y(); });
  auto source_on = [&](double y, double x0, double x1) {
    auto it = std::lower_bound(cut_sources.begin(), cut_sources.end(), y - 10 * kEpsY,
                               [](const Vec2& s, double low) { return s.y() <= low; });
    for (; it != cut_sources.end() && it->y() < y + 10 * kEpsY; ++it) {
      if (it->x() >= x0 - kEpsLen && it->x() <= x1 + kEpsLen) return true;
    }
    return false;
  };
  std::vector<SweepCell>& cells = out.cells;
  auto add_neighbours = [&cells](int a, int b) {
    if (a == b) return;
    auto& na = cells[a].neighbours;
    if (std::find(na.begin(), na.end(), b) == na.end()) na.push_back(b);
    auto& nb = cells[b].neighbours;
    if (std::find(nb.begin(), nb.end(), a) == nb.end()) nb.push_back(a);
  };

  // One pass up the slabs: a slab's trapezoids, then each one either extends the cell of the
  // single trapezoid below it or starts a cell. Only the slab below is kept.
  std::vector<Trapezoid> below, slab;
  std::vector<const Edge*> active;
  std::vector<std::pair<double, const Edge*>> crossings;
  size_t next_edge = 0;
  double trapezoids = 0;
  for (size_t i = 0; i + 1 < lines.size(); ++i) {
    const double y0 = lines[i], y1 = lines[i + 1];
    while (next_edge < edges.size() && edges[next_edge].low.y() <= y0 + kEpsY) {
      active.push_back(&edges[next_edge++]);
    }
    active.erase(std::remove_if(active.begin(), active.end(),
                                [y0](const Edge* e) { return e->high.y() <= y0 + kEpsY; }),
                 active.end());
    const double ym = 0.5 * (y0 + y1);
    crossings.clear();
    for (const Edge* e : active) crossings.emplace_back(e->XAt(ym), e);
    std::sort(crossings.begin(), crossings.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    // The sweep's time and memory grow with the trapezoids: stop before they exceed the limit.
    trapezoids += static_cast<double>(crossings.size() / 2);
    if (trapezoids > max_trapezoids) {
      return Status::ResourceExhausted(
          "the decomposition needs more than " + WholeNumber(max_trapezoids) +
          " trapezoids (limit); simplify the boundary or the obstacles");
    }
    slab.clear();
    for (size_t k = 0; k + 1 < crossings.size(); k += 2) {
      const Edge* l = crossings[k].second;
      const Edge* r = crossings[k + 1].second;
      slab.push_back({y0, y1, l->XAt(y0), r->XAt(y0), l->XAt(y1), r->XAt(y1), -1});
    }

    std::vector<int> uppers_of_below(below.size(), 0);
    std::vector<std::vector<int>> lowers(slab.size());
    // Both slabs' trapezoids are disjoint and ordered left to right along the line between
    // them, so the overlapping pairs are found in one merge-like pass.
    size_t first = 0;
    for (size_t b = 0; b < slab.size(); ++b) {
      const Trapezoid& tb = slab[b];
      while (first < below.size() && below[first].xr_high - tb.xl_low <= kEpsLen) ++first;
      for (size_t a = first; a < below.size() && below[a].xl_high < tb.xr_low - kEpsLen; ++a) {
        if (overlap(below[a].xl_high, below[a].xr_high, tb.xl_low, tb.xr_low) > kEpsLen) {
          lowers[b].push_back(static_cast<int>(a));
          ++uppers_of_below[a];
        }
      }
    }
    for (size_t b = 0; b < slab.size(); ++b) {
      Trapezoid& tb = slab[b];
      bool merged = false;
      if (lowers[b].size() == 1) {
        const Trapezoid& ta = below[lowers[b][0]];
        merged = uppers_of_below[lowers[b][0]] == 1 && std::abs(ta.xl_high - tb.xl_low) < kEpsLen &&
                 std::abs(ta.xr_high - tb.xr_low) < kEpsLen &&
                 !source_on(tb.y_low, tb.xl_low, tb.xr_low);
        if (merged) {
          tb.cell = ta.cell;
          cells[tb.cell].left_right.push_back({tb.y_high, tb.xl_high, tb.xr_high});
          cells[tb.cell].y_top = tb.y_high;
        }
      }
      if (!merged) {
        tb.cell = static_cast<int>(cells.size());
        SweepCell cell;
        cell.y_bottom = tb.y_low;
        cell.y_top = tb.y_high;
        cell.left_right = {{tb.y_low, tb.xl_low, tb.xr_low}, {tb.y_high, tb.xl_high, tb.xr_high}};
        cells.push_back(std::move(cell));
        for (int a : lowers[b]) add_neighbours(below[a].cell, tb.cell);
      }
    }
    std::swap(below, slab);
  }

  // Number in sweep order: lowest bottom first, then leftmost.
  std::vector<int> order(cells.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&cells](int a, int b) {
    if (std::abs(cells[a].y_bottom - cells[b].y_bottom) > kEpsY) {
      return cells[a].y_bottom < cells[b].y_bottom;
    }
    return cells[a].left_right.front().x_left < cells[b].left_right.front().x_left;
  });
  std::vector<int> number_of(cells.size());
  for (size_t rank = 0; rank < order.size(); ++rank)
    number_of[order[rank]] = static_cast<int>(rank) + 1;
  std::vector<SweepCell> numbered;
  numbered.reserve(cells.size());
  for (int index : order) {
    SweepCell cell = std::move(cells[index]);
    cell.number = number_of[index];
    for (int& n : cell.neighbours) n = number_of[n];
    std::sort(cell.neighbours.begin(), cell.neighbours.end());
    numbered.push_back(std::move(cell));
  }
  out.cells = std::move(numbered);
  return out;
}

Decomposition Decompose(const ValidField& field, double sweep_angle_rad) {
  return *DecomposeBounded(field, sweep_angle_rad, std::numeric_limits<double>::infinity());
}

std::vector<Cell> CellsInFieldFrame(const Decomposition& decomposition) {
  std::vector<Cell> cells;
  cells.reserve(decomposition.cells.size());
  for (const SweepCell& sc : decomposition.cells) {
    Cell cell;
    cell.number = sc.number;
    cell.polygon.outer = RotateRing(sc.Outline(), decomposition.sweep_angle_rad);
    cell.area_m2 = sc.Area();
    cell.neighbours = sc.neighbours;
    cells.push_back(std::move(cell));
  }
  return cells;
}

StatusOr<double> BestSweepAngleBounded(const ValidField& field, double max_trapezoids) {
  std::vector<double> candidates;
  for (int deg = 0; deg < 180; ++deg) candidates.push_back(deg * M_PI / 180);
  auto add_ring = [&candidates](const Ring& ring) {
    for (size_t i = 0, n = ring.size(); i < n; ++i) {
      const Vec2 d = ring[(i + 1) % n] - ring[i];
      double a = std::atan2(d.y(), d.x());
      a = std::fmod(a + 2 * M_PI, M_PI);
      candidates.push_back(a);
    }
  };
  for (const Polygon& poly : field.free_space) {
    add_ring(poly.outer);
    for (const Ring& hole : poly.holes) add_ring(hole);
  }
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end(),
                               [](double a, double b) { return b - a < 1e-9; }),
                   candidates.end());
  double best_angle = 0, best_sum = std::numeric_limits<double>::max();
  double budget = max_trapezoids;
  for (double angle : candidates) {
    StatusOr<Decomposition> bounded = DecomposeBounded(field, angle, budget);
    if (!bounded.ok()) {
      return Status::ResourceExhausted(
          "the automatic sweep angle search (" + std::to_string(candidates.size()) +
          " candidate angles) needs more than " + WholeNumber(max_trapezoids) +
          " trapezoids (limit); give sweep_angle_deg");
    }
    const Decomposition& d = *bounded;
    for (const SweepCell& c : d.cells) budget -= static_cast<double>(c.left_right.size() - 1);
    double sum = 0;
    for (const SweepCell& c : d.cells) sum += c.y_top - c.y_bottom;
    if (sum < best_sum - 1e-9) {
      best_sum = sum;
      best_angle = angle;
    }
  }
  return best_angle;
}

double BestSweepAngle(const ValidField& field) {
  return *BestSweepAngleBounded(field, std::numeric_limits<double>::infinity());
}

}  // namespace furrow
