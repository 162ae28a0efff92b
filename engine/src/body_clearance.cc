#include "engine/body_clearance.h"

#include <algorithm>
#include <boost/geometry/geometries/multi_point.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <cmath>
#include <iterator>

#include "bg.h"

namespace furrow {

namespace {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;
using WallTree = bgi::rtree<bgx::SegmentBg, bgi::rstar<16>>;

WallTree BuildWalls(const MultiPolygon& free_space) {
  std::vector<bgx::SegmentBg> walls;
  auto add_ring = [&walls](const Ring& ring) {
    for (size_t i = 0, n = ring.size(); i < n; ++i) {
      walls.emplace_back(bgx::ToBg(ring[i]), bgx::ToBg(ring[(i + 1) % n]));
    }
  };
  for (const Polygon& poly : free_space) {
    add_ring(poly.outer);
    for (const Ring& hole : poly.holes) add_ring(hole);
  }
  return WallTree(walls.begin(), walls.end());
}

// The body placed at a pose, in the field frame.
std::vector<Vec2> Place(const Ring& body, const BodyPose& pose) {
  std::vector<Vec2> out;
  out.reserve(body.size());
  for (const Vec2& p : body) out.push_back(pose.position + Rotate(p, pose.heading_rad));
  return out;
}

// Counter-clockwise convex hull of the body at two poses (a polygon whose outer ring is closed).
bgx::Polygon SweptHull(const Ring& body, const BodyPose& a, const BodyPose& b) {
  bg::model::multi_point<bgx::Point> points;
  for (const Vec2& p : Place(body, a)) points.push_back(bgx::ToBg(p));
  for (const Vec2& p : Place(body, b)) points.push_back(bgx::ToBg(p));
  bgx::Polygon hull;
  bg::convex_hull(points, hull);
  bg::correct(hull);
  return hull;
}

// How much of the true sweep between two poses the hull may miss: the sagitta of the farthest
// body point's arc about the step's turn centre (the circle through both positions with the
// heading change as its angle).
double StepBound(const BodyPose& a, const BodyPose& b, double body_radius_m) {
  const double turn = std::abs(WrapAngle(b.heading_rad - a.heading_rad));
  if (turn < 1e-12) return 0;
  const double chord = (b.position - a.position).norm();
  const double rho = chord / (2 * std::sin(turn / 2)) + body_radius_m;
  return rho * (1 - std::cos(turn / 2));
}

Vec2 ClosestOnSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return a + t * d;
}

struct Nearest {
  double distance_m = std::numeric_limits<double>::infinity();
  Vec2 body_point = Vec2::Zero();
};

// Distance between a wall and a convex hull it does not cross: attained at a vertex of one of
// them.
Nearest WallToHull(const bgx::SegmentBg& wall, const bgx::Ring& hull) {
  const Vec2 a = bgx::FromBg(wall.first), b = bgx::FromBg(wall.second);
  Nearest out;
  for (size_t i = 0; i + 1 < hull.size(); ++i) {
    const Vec2 v = bgx::FromBg(hull[i]), w = bgx::FromBg(hull[i + 1]);
    const double dv = (ClosestOnSegment(v, a, b) - v).norm();
    if (dv < out.distance_m) out = {dv, v};
    for (const Vec2& end : {a, b}) {
      const Vec2 q = ClosestOnSegment(end, v, w);
      const double de = (q - end).norm();
      if (de < out.distance_m) out = {de, q};
    }
  }
  return out;
}

class BodyMeter {
 public:
  BodyMeter(const MultiPolygon& free_space, const Ring& body)
      : free_(bgx::ToBg(free_space)), walls_(BuildWalls(free_space)), body_(body) {
    bg::envelope(free_, extent_);
    reach_cap_m_ = bg::distance(extent_.min_corner(), extent_.max_corner()) + 1;
    body_radius_m_ = BodyRadius(body);
  }

  BodyClearance Measure(const std::vector<BodyPose>& poses) {
    BodyClearance out;
    if (poses.empty() || walls_.empty() || body_.size() < 3) return out;
    const size_t steps = std::max<size_t>(1, poses.size() - 1);
    for (size_t i = 0; i < steps; ++i) {
      const BodyPose& a = poses[i];
      const BodyPose& b = poses[std::min(i + 1, poses.size() - 1)];
      const double bound = StepBound(a, b, body_radius_m_);
      out.sweep_error_m = std::max(out.sweep_error_m, bound);
      const Nearest step = Step(SweptHull(body_, a, b), out.min_clearance_m + bound);
      const double clearance = step.distance_m - bound;
      if (clearance < out.min_clearance_m) {
        out.min_clearance_m = clearance;
        out.where = step.body_point;
        out.pose = static_cast<int>(i);
        out.segment = a.segment;
        out.s_m = a.s_m;
        out.t_s = a.t_s;
      }
    }
    out.area_outside_m2 = AreaOutside();
    return out;
  }

 private:
  // The clearance of one swept hull (negative: minus its depth beyond the walls), looking only
  // at walls within `reach_m` of it (farther ones cannot beat the best so far).
  Nearest Step(const bgx::Polygon& hull, double reach_m) {
    reach_m = std::isfinite(reach_m) ? std::max(reach_m, 0.0) : reach_cap_m_;
    bgx::Box box;
    bg::envelope(hull, box);
    box.min_corner() = {box.min_corner().x() - reach_m, box.min_corner().y() - reach_m};
    box.max_corner() = {box.max_corner().x() + reach_m, box.max_corner().y() + reach_m};
    std::vector<bgx::SegmentBg> near;
    walls_.query(bgi::intersects(box), std::back_inserter(near));
    Nearest best;
    bool crossing = false;
    for (const bgx::SegmentBg& wall : near) {
      if (bg::intersects(wall, hull)) {
        crossing = true;
        continue;
      }
      const Nearest n = WallToHull(wall, hull.outer());
      if (n.distance_m < best.distance_m) best = n;
    }
    // A hull that crosses no wall lies wholly inside or wholly outside, like the body it shares
    // with the previous step: ask again only after a crossing.
    if (!crossing && inside_unknown_) {
      // Its centroid, not a vertex: a vertex may lie on a wall within rounding, and a hull
      // deep in an obstacle would then count as inside.
      bgx::Point centre;
      bg::centroid(hull, centre);
      inside_ = bg::covered_by(centre, free_);
      inside_unknown_ = false;
    }
    if (crossing || !inside_) {
      inside_unknown_ = true;
      RecordOutside(hull);
      return Depth(hull, near);
    }
    return best;
  }

  // Minus the depth of a hull beyond the walls: its deepest corner outside the free space, or the
  // wall corner deepest inside it.
  Nearest Depth(const bgx::Polygon& hull, const std::vector<bgx::SegmentBg>& near) const {
    Nearest deepest{0, bgx::FromBg(hull.outer().front())};
    for (const bgx::Point& v : hull.outer()) {
      if (bg::covered_by(v, free_)) continue;
      for (auto it = walls_.qbegin(bgi::nearest(v, 1)); it != walls_.qend(); ++it) {
        const double d = bg::distance(v, *it);
        if (d > deepest.distance_m) deepest = {d, bgx::FromBg(v)};
      }
    }
    const bgx::Linestring outline(hull.outer().begin(), hull.outer().end());
    for (const bgx::SegmentBg& wall : near) {
      for (const bgx::Point& corner : {wall.first, wall.second}) {
        if (!bg::within(corner, hull)) continue;
        const double d = bg::distance(corner, outline);
        if (d > deepest.distance_m) deepest = {d, bgx::FromBg(corner)};
      }
    }
    return {-deepest.distance_m, deepest.body_point};
  }

  void RecordOutside(const bgx::Polygon& hull) {
    if (blocked_.empty()) {
      bgx::Box frame = extent_;
      const double pad = 2 * body_radius_m_ + 1;
      frame.min_corner() = {frame.min_corner().x() - pad, frame.min_corner().y() - pad};
      frame.max_corner() = {frame.max_corner().x() + pad, frame.max_corner().y() + pad};
      bgx::Polygon frame_poly;
      bg::convert(frame, frame_poly);
      bg::difference(frame_poly, free_, blocked_);
    }
    bgx::MultiPolygon piece;
    bg::intersection(hull, blocked_, piece);
    if (!piece.empty()) outside_pieces_.push_back(std::move(piece));
  }

  // The union of the pieces outside, merged pairwise (a running union costs the square of
  // the steps outside: minutes for a plan that leaves the field for thousands of steps).
  double AreaOutside() {
    std::vector<bgx::MultiPolygon> level = std::move(outside_pieces_);
    while (level.size() > 1) {
      std::vector<bgx::MultiPolygon> next((level.size() + 1) / 2);
      for (size_t i = 0; i + 1 < level.size(); i += 2)
        bg::union_(level[i], level[i + 1], next[i / 2]);
      if (level.size() % 2 == 1) next.back() = std::move(level.back());
      level = std::move(next);
    }
    return level.empty() ? 0.0 : bg::area(level.front());
  }

  bgx::MultiPolygon free_;
  WallTree walls_;
  Ring body_;
  bgx::Box extent_;
  double reach_cap_m_ = 0;
  double body_radius_m_ = 0;
  bool inside_unknown_ = true;
  bool inside_ = true;
  bgx::MultiPolygon blocked_;  // everything near the field that is not free space
  std::vector<bgx::MultiPolygon> outside_pieces_;  // of the swept body outside the free space
};

// The heading step whose bound at distance rho_m from the turn centre is tolerance_m.
int TurnSteps(double turn_rad, double rho_m, double tolerance_m) {
  const double max_step = 2 * std::acos(std::max(-1.0, 1 - tolerance_m / std::max(rho_m, 1e-9)));
  return std::max(1, static_cast<int>(std::ceil(std::abs(turn_rad) / max_step)));
}

}  // namespace

Ring BoxBody(double length_m, double width_m) {
  const double x = length_m / 2, y = width_m / 2;
  return {{-x, -y}, {x, -y}, {x, y}, {-x, y}};
}

double BodyRadius(const Ring& body) {
  double r = 0;
  for (const Vec2& p : body) r = std::max(r, p.norm());
  return r;
}

double BodyReach(const Ring& body) {
  double x = 0;
  for (const Vec2& p : body) x = std::max(x, std::abs(p.x()));
  return x;
}

double LaneClearance(const RobotParams& robot, double tool_width_m) {
  double y = 0;
  for (const Vec2& p : robot.Outline()) y = std::max(y, std::abs(p.y()));
  return std::max(y, tool_width_m / 2) + robot.clearance_m;
}

double CentreClearance(const RobotParams& robot, double tool_width_m) {
  return std::max(BodyRadius(robot.Outline()), tool_width_m / 2) + robot.clearance_m;
}

MultiPolygon WorkableArea(const MultiPolygon& free_space, const RobotParams& robot,
                          double tool_width_m) {
  const double band_m = CentreClearance(robot, tool_width_m) - tool_width_m / 2;
  const bgx::MultiPolygon free = bgx::ToBg(free_space);
  if (band_m <= 0) return free_space;
  namespace strategy = bg::strategy::buffer;
  bgx::MultiPolygon out;
  bg::buffer(free, out, strategy::distance_symmetric<double>(-band_m), strategy::side_straight(),
             strategy::join_round(72), strategy::end_flat(), strategy::point_square());
  return bgx::FromBg(out);
}

BodyClearance MeasureBodyClearance(const MultiPolygon& free_space, const Ring& body,
                                   const std::vector<BodyPose>& poses) {
  return BodyMeter(free_space, body).Measure(poses);
}

BodyClearance MeasureBodyClearance(const MultiPolygon& free_space, const Ring& body,
                                   const std::vector<Segment>& segments, double tolerance_m) {
  return MeasureBodyClearance(free_space, body,
                              BodyPosesOfSegments(segments, BodyRadius(body), tolerance_m));
}

std::vector<BodyPose> BodyPosesOfSegments(const std::vector<Segment>& segments,
                                          double body_radius_m, double tolerance_m) {
  std::vector<BodyPose> poses;
  double s0 = 0;
  for (size_t i = 0; i < segments.size(); ++i) {
    const Segment& seg = segments[i];
    const int index = static_cast<int>(i);
    const double heading = seg.HeadingAt(0);
    if (!poses.empty()) {
      // A joint where the heading jumps: the robot turns in place there.
      const BodyPose last = poses.back();
      const double turn = WrapAngle(heading - last.heading_rad);
      const int n = TurnSteps(turn, body_radius_m, tolerance_m);
      for (int k = 1; k <= n && std::abs(turn) > 1e-9; ++k) {
        poses.push_back({last.position, last.heading_rad + turn * k / n, index, s0});
      }
    }
    const int n = seg.kind == SegmentKind::kArc
                      ? TurnSteps(seg.sweep_rad, seg.radius_m + body_radius_m, tolerance_m)
                      : 1;
    for (int k = poses.empty() ? 0 : 1; k <= n; ++k) {
      const double s = seg.length_m * k / n;
      poses.push_back({seg.PointAt(s), seg.HeadingAt(s), index, s0 + s});
    }
    s0 += seg.length_m;
  }
  return poses;
}

std::vector<BodyPose> BodyPosesOfTrack(const std::vector<TrackedPose>& track) {
  std::vector<BodyPose> poses;
  poses.reserve(track.size());
  for (const TrackedPose& p : track) {
    if (!std::isfinite(p.t_s) || !std::isfinite(p.pose.x_m) || !std::isfinite(p.pose.y_m) ||
        !std::isfinite(p.pose.theta_rad)) {
      continue;
    }
    const double s = p.path_s_m && std::isfinite(*p.path_s_m) ? *p.path_s_m : 0;
    poses.push_back({p.pose.position(), p.pose.theta_rad, -1, s, p.t_s});
  }
  return poses;
}

std::vector<BodyPose> BodyPosesOfRun(const SimulationResult& run) {
  std::vector<BodyPose> poses;
  poses.reserve(run.samples.size());
  for (const SimSample& s : run.samples) {
    poses.push_back({s.pose.position(), s.pose.theta_rad, s.segment, s.ref_s_m, s.t_s});
  }
  return poses;
}

}  // namespace furrow
