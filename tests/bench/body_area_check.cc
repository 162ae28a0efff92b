// An independent check of the body invariant: the robot's footprint swept along a planned mission
// and along a simulated run, measured with GEOS (through GDAL's OGR geometry) rather than with
// the engine's own body_clearance code, so that a fault there cannot hide itself.
//
// Run: build/tests/body_area_check MISSION.json RUN.csv    (RUN.csv: furrow simulate --csv)
//      build/tests/body_area_check --header                (the column names)
// Prints one row: the planned and the tracked body's area outside the free area (over the
// boundary or into obstacles) and inside obstacles (m²), their closest approach to a wall (m;
// negative: how deep the body reaches beyond it), the largest lateral error of the run (m), the
// planned path length (m) and the run time (s).
//
// The body is the mission's footprint (params.robot.footprint, around the tracked reference
// point: the rear axle for a car) at each pose; consecutive placements are joined by their
// convex hull (exact for a straight step). Planned poses: every kStepM along each segment,
// heading along it (a reverse segment faces backwards); where two segments meet at an angle the
// body is placed at both headings, and the turn on the spot between them is not counted (a car
// cannot drive it at all). Tracked poses: the run's poses (x, y, theta), one per kStepM or
// kTurnStepRad of motion.
#include <ogr_geometry.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr double kStepM = 0.02;
constexpr double kTurnStepRad = M_PI / 90;  // 2 degrees, between tracked poses kept

struct Pose {
  double x, y, heading;
};

using Footprint = std::vector<std::pair<double, double>>;
using GeometryPtr = std::unique_ptr<OGRGeometry>;

GeometryPtr Own(OGRGeometry* g) {
  return GeometryPtr(g);
}

OGRPolygon* PolygonOf(const nlohmann::json& ring) {
  auto* linear = new OGRLinearRing();
  for (const auto& p : ring) linear->addPoint(p.at(0).get<double>(), p.at(1).get<double>());
  linear->closeRings();
  auto* polygon = new OGRPolygon();
  polygon->addRingDirectly(linear);
  return polygon;
}

// The field's boundary polygon and the union of its obstacles.
struct Walls {
  GeometryPtr boundary, obstacles, free;
};

Walls WallsOf(const nlohmann::json& field) {
  Walls w;
  w.boundary.reset(PolygonOf(field.at("boundary")));
  OGRMultiPolygon obstacles;
  for (const auto& ring : field.value("obstacles", nlohmann::json::array())) {
    obstacles.addGeometryDirectly(PolygonOf(ring));
  }
  w.obstacles =
      obstacles.IsEmpty() ? GeometryPtr(new OGRPolygon()) : Own(obstacles.UnionCascaded());
  w.free = Own(w.boundary->Difference(w.obstacles.get()));
  return w;
}

// The footprint placed at a pose, as its corners.
void Place(const Footprint& body, const Pose& p, OGRMultiPoint* out) {
  const double c = std::cos(p.heading), s = std::sin(p.heading);
  for (const auto& [bx, by] : body) {
    OGRPoint corner(p.x + c * bx - s * by, p.y + s * bx + c * by);
    out->addGeometry(&corner);
  }
}

// The area the body sweeps along each piece's consecutive poses: the union of every step's
// convex hull (of a one-pose piece: the body there).
GeometryPtr Sweep(const Footprint& body, const std::vector<std::vector<Pose>>& pieces) {
  OGRMultiPolygon steps;
  for (const std::vector<Pose>& poses : pieces) {
    for (size_t i = 0; i == 0 || i + 1 < poses.size(); ++i) {
      OGRMultiPoint corners;
      Place(body, poses[i], &corners);
      if (i + 1 < poses.size()) Place(body, poses[i + 1], &corners);
      GeometryPtr hull = Own(corners.ConvexHull());
      if (hull && wkbFlatten(hull->getGeometryType()) == wkbPolygon) {
        steps.addGeometryDirectly(hull.release());
      }
    }
  }
  return Own(steps.UnionCascaded());
}

// The deepest point of `outside` (the swept body less the free area) from the free area, m.
double Depth(const OGRGeometry& outside, const OGRGeometry& free) {
  double depth = 0;
  auto visit_ring = [&](const OGRLinearRing* ring) {
    for (int i = 0; i < ring->getNumPoints(); ++i) {
      OGRPoint p(ring->getX(i), ring->getY(i));
      depth = std::max(depth, p.Distance(&free));
    }
  };
  auto visit_polygon = [&](const OGRPolygon* polygon) {
    visit_ring(polygon->getExteriorRing());
    for (int k = 0; k < polygon->getNumInteriorRings(); ++k)
      visit_ring(polygon->getInteriorRing(k));
  };
  const OGRwkbGeometryType type = wkbFlatten(outside.getGeometryType());
  if (type == wkbPolygon) visit_polygon(outside.toPolygon());
  if (type == wkbMultiPolygon || type == wkbGeometryCollection) {
    for (const OGRGeometry* part : *outside.toGeometryCollection()) {
      if (wkbFlatten(part->getGeometryType()) == wkbPolygon) visit_polygon(part->toPolygon());
    }
  }
  return depth;
}

// Polygonal area, m² (lines and points that the overlay leaves have none).
double Area(const OGRGeometry* g) {
  if (g == nullptr || g->IsEmpty()) return 0;
  switch (wkbFlatten(g->getGeometryType())) {
    case wkbPolygon:
      return g->toPolygon()->get_Area();
    case wkbMultiPolygon:
    case wkbGeometryCollection:
      return g->toGeometryCollection()->get_Area();
    default:
      return 0;
  }
}

struct BodyFigures {
  double outside_m2 = 0, in_obstacles_m2 = 0, closest_m = 0;
};

BodyFigures Measure(const Footprint& body, const std::vector<std::vector<Pose>>& pieces,
                    const Walls& walls) {
  const GeometryPtr swept = Sweep(body, pieces);
  const GeometryPtr outside = Own(swept->Difference(walls.free.get()));
  const GeometryPtr in_obstacles = Own(swept->Intersection(walls.obstacles.get()));
  BodyFigures f;
  f.outside_m2 = Area(outside.get());
  f.in_obstacles_m2 = Area(in_obstacles.get());
  if (f.outside_m2 > 1e-9) {
    f.closest_m = -Depth(*outside, *walls.free);
  } else {
    const GeometryPtr wall_lines = Own(walls.free->Boundary());
    f.closest_m = swept->Distance(wall_lines.get());
  }
  return f;
}

// ---- planned poses --------------------------------------------------------------------------

double SegmentLength(const nlohmann::json& s) {
  if (s.at("kind") == "arc") {
    return std::abs(s.at("sweep_rad").get<double>()) * s.at("radius_m").get<double>();
  }
  const double dx = s.at("end").at(0).get<double>() - s.at("start").at(0).get<double>();
  const double dy = s.at("end").at(1).get<double>() - s.at("start").at(1).get<double>();
  return std::hypot(dx, dy);
}

// The pose at fraction t of a segment, heading the way the body faces.
Pose SegmentPose(const nlohmann::json& s, double t) {
  const bool reverse = s.value("reverse", false);
  Pose p{};
  if (s.at("kind") == "arc") {
    const double cx = s.at("center").at(0).get<double>(), cy = s.at("center").at(1).get<double>();
    const double r = s.at("radius_m").get<double>(), sweep = s.at("sweep_rad").get<double>();
    const double a0 =
        std::atan2(s.at("start").at(1).get<double>() - cy, s.at("start").at(0).get<double>() - cx);
    const double a = a0 + t * sweep;
    p = {cx + r * std::cos(a), cy + r * std::sin(a), a + (sweep > 0 ? M_PI_2 : -M_PI_2)};
  } else {
    const double x0 = s.at("start").at(0).get<double>(), y0 = s.at("start").at(1).get<double>();
    const double x1 = s.at("end").at(0).get<double>(), y1 = s.at("end").at(1).get<double>();
    p = {x0 + t * (x1 - x0), y0 + t * (y1 - y0), std::atan2(y1 - y0, x1 - x0)};
  }
  if (reverse) p.heading += M_PI;
  return p;
}

// The poses along each segment, every kStepM at most.
std::vector<std::vector<Pose>> PlannedPoses(const nlohmann::json& segments, double* length_m) {
  std::vector<std::vector<Pose>> pieces;
  *length_m = 0;
  for (const auto& s : segments) {
    const double length = SegmentLength(s);
    if (length <= 1e-9) continue;
    *length_m += length;
    const int steps = std::max(1, static_cast<int>(std::ceil(length / kStepM)));
    std::vector<Pose>& piece = pieces.emplace_back();
    for (int k = 0; k <= steps; ++k)
      piece.push_back(SegmentPose(s, static_cast<double>(k) / steps));
  }
  return pieces;
}

// ---- tracked poses --------------------------------------------------------------------------

struct Run {
  std::vector<Pose> poses;
  double max_lateral_m = 0, run_time_s = 0;
};

Run ReadRun(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::map<std::string, size_t> column;
  {
    std::stringstream header(line);
    std::string name;
    for (size_t i = 0; std::getline(header, name, ','); ++i) column[name] = i;
  }
  for (const char* name : {"t_s", "x_m", "y_m", "theta_rad", "lateral_m"}) {
    if (!column.count(name)) throw std::runtime_error(path + ": no column " + name);
  }
  Run run;
  std::vector<std::string> cells;
  while (std::getline(in, line)) {
    cells.clear();
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    auto at = [&](const char* name) { return std::stod(cells.at(column[name])); };
    const Pose p{at("x_m"), at("y_m"), at("theta_rad")};
    run.max_lateral_m = std::max(run.max_lateral_m, std::abs(at("lateral_m")));
    run.run_time_s = at("t_s");
    if (!run.poses.empty()) {
      const Pose& last = run.poses.back();
      if (std::hypot(p.x - last.x, p.y - last.y) < kStepM &&
          std::abs(std::remainder(p.heading - last.heading, 2 * M_PI)) < kTurnStepRad) {
        continue;
      }
    }
    run.poses.push_back(p);
  }
  return run;
}

Footprint FootprintOf(const nlohmann::json& robot) {
  Footprint body;
  for (const auto& p : robot.at("footprint")) body.emplace_back(p.at(0), p.at(1));
  return body;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--header") == 0) {
    std::printf("%12s %12s %11s %12s %12s %11s %10s %9s %8s\n", "plan_out_m2", "plan_obst_m2",
                "plan_near_m", "track_out_m2", "track_obst_m2", "track_near_m", "lat_max_m",
                "length_m", "run_s");
    return 0;
  }
  if (argc != 3) {
    std::fprintf(stderr, "usage: body_area_check MISSION.json RUN.csv | --header\n");
    return 2;
  }
  try {
    std::ifstream mission_file(argv[1]);
    const nlohmann::json mission = nlohmann::json::parse(mission_file);
    const Walls walls = WallsOf(mission.at("field"));
    const Footprint body = FootprintOf(mission.at("params").at("robot"));
    double length_m = 0;
    const BodyFigures planned =
        Measure(body, PlannedPoses(mission.at("segments"), &length_m), walls);
    const Run run = ReadRun(argv[2]);
    const BodyFigures tracked = Measure(body, {run.poses}, walls);
    std::printf("%12.3f %12.3f %11.3f %12.3f %12.3f %11.3f %10.3f %9.1f %8.1f\n",
                planned.outside_m2, planned.in_obstacles_m2, planned.closest_m, tracked.outside_m2,
                tracked.in_obstacles_m2, tracked.closest_m, run.max_lateral_m, length_m,
                run.run_time_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "body_area_check: %s\n", e.what());
    return 2;
  }
  return 0;
}
