#include "api/geojson.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "engine/planner.h"

namespace furrow::api {
namespace {

using json = nlohmann::json;

// WGS 84 ellipsoid.
constexpr double kA_m = 6378137.0;
constexpr double kF = 1 / 298.257223563;
constexpr double kE2 = kF * (2 - kF);
constexpr double kDegPerRad = 180 / M_PI;

// Metres per radian of latitude (meridional radius) and of longitude at latitude lat_deg.
double MeridionalRadius(double lat_deg) {
  const double s = std::sin(lat_deg / kDegPerRad);
  return kA_m * (1 - kE2) / std::pow(1 - kE2 * s * s, 1.5);
}
double ParallelRadius(double lat_deg) {
  const double s = std::sin(lat_deg / kDegPerRad);
  return kA_m / std::sqrt(1 - kE2 * s * s) * std::cos(lat_deg / kDegPerRad);
}

// A closed lon/lat rectangle width_m east by height_m north from (lon0, lat0): over tens of
// metres the geodesic lengths of its southern side and its meridians are width_m and height_m to
// well under 1 um; the northern side, on a higher parallel, is shorter by about
// width x height x tan(lat) / radius (6e-5 m for the 24 m x 15 m square at 48 N).
json Rectangle(double lon0, double lat0, double width_m, double height_m) {
  const double dlat = height_m / MeridionalRadius(lat0) * kDegPerRad;
  const double dlon = width_m / ParallelRadius(lat0) * kDegPerRad;
  return json::array({json::array({lon0, lat0}), json::array({lon0 + dlon, lat0}),
                      json::array({lon0 + dlon, lat0 + dlat}), json::array({lon0, lat0 + dlat}),
                      json::array({lon0, lat0})});
}

json Feature(json rings, json properties = json::object()) {
  return {{"type", "Feature"},
          {"properties", std::move(properties)},
          {"geometry", {{"type", "Polygon"}, {"coordinates", std::move(rings)}}}};
}

json Square() {
  return Feature(json::array({Rectangle(11.0, 48.0, 24, 15)}), {{"name", "square"}});
}

void ExpectError(const json& feature, const std::string& pointer,
                 StatusCode code = StatusCode::kInvalidArgument) {
  ApiResult<GeoField> r = FieldFromGeoJson(feature);
  ASSERT_FALSE(r.ok()) << feature.dump();
  EXPECT_EQ(r.error().pointer, pointer) << r.error().ToString();
  EXPECT_EQ(r.error().code, code) << r.error().ToString();
  EXPECT_FALSE(r.error().detail.empty());
  EXPECT_EQ(r.error().ToString().find('\n'), std::string::npos);
}

double Length(const Vec2& a, const Vec2& b) {
  return (b - a).norm();
}

// ---- fields -----------------------------------------------------------------------------------

TEST(FieldFromGeoJson, SquareKeepsItsGeodesicSidesAtTheUtmScale) {
  ApiResult<GeoField> r = FieldFromGeoJson(Square());
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  const Field& f = r->field;
  EXPECT_EQ(f.name, "square");
  ASSERT_EQ(f.boundary.size(), 4u);  // the closing repeat is dropped
  EXPECT_TRUE(f.obstacles.empty());
  EXPECT_EQ(r->projection.rfind("EPSG:32632 +e0=", 0), 0u) << r->projection;
  // UTM's point scale 2 degrees of longitude off the central meridian (9 E):
  // k = 0.9996 (1 + (1 + eta^2) (dlon cos lat)^2 / 2), exact to ~1e-7 here.
  const double lat = 48.0 / kDegPerRad;
  const double dlon = (11.0 + 12 / ParallelRadius(48.0) * kDegPerRad - 9.0) / kDegPerRad;
  const double eta2 = kE2 / (1 - kE2) * std::cos(lat) * std::cos(lat);
  const double k = 0.9996 * (1 + (1 + eta2) * std::pow(dlon * std::cos(lat), 2) / 2);
  const double sides[] = {
      Length(f.boundary[0], f.boundary[1]), Length(f.boundary[1], f.boundary[2]),
      Length(f.boundary[2], f.boundary[3]), Length(f.boundary[3], f.boundary[0])};
  // The northern side runs along the parallel at the square's top latitude.
  const double dlon_rad = 24 / ParallelRadius(48.0);
  const double top_lat = 48.0 + 15 / MeridionalRadius(48.0) * kDegPerRad;
  const double geodesic[] = {24, 15, ParallelRadius(top_lat) * dlon_rad, 15};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(sides[i], geodesic[i], 0.01) << i;
    EXPECT_NEAR(sides[i] / geodesic[i], k, 2e-6) << i;
  }
  // The local origin is the bounding box's minimum rounded down: coordinates stay small.
  for (const Vec2& p : f.boundary) {
    EXPECT_GE(p.x(), 0);
    EXPECT_GE(p.y(), 0);
    EXPECT_LT(p.x(), 30);
    EXPECT_LT(p.y(), 30);
  }
}

TEST(FieldFromGeoJson, LonLatRoundTripsThroughTheLocalFrame) {
  ApiResult<GeoField> r = FieldFromGeoJson(Square());
  ASSERT_TRUE(r.ok());
  for (const auto& [lon, lat] : {std::pair{11.0, 48.0}, {11.0002, 48.0001}, {10.9, 47.95}}) {
    ApiResult<Vec2> local = ProjectLonLat(r->projection, lon, lat);
    ASSERT_TRUE(local.ok()) << local.error().ToString();
    ApiResult<std::pair<double, double>> back = UnprojectToLonLat(r->projection, *local);
    ASSERT_TRUE(back.ok());
    EXPECT_NEAR(back->first, lon, 1e-7);
    EXPECT_NEAR(back->second, lat, 1e-7);
  }
  // The boundary's first corner is where ProjectLonLat puts it.
  ApiResult<Vec2> corner = ProjectLonLat(r->projection, 11.0, 48.0);
  ASSERT_TRUE(corner.ok());
  EXPECT_NEAR((*corner - r->field.boundary[0]).norm(), 0, 1e-9);
}

TEST(FieldFromGeoJson, ZoneAndHemisphereFollowTheCentroid) {
  const std::pair<std::pair<double, double>, const char*> cases[] = {
      {{11.0, 48.0}, "EPSG:32632 "},    // Bavaria
      {{-122.4, 37.8}, "EPSG:32610 "},  // California
      {{151.2, -33.9}, "EPSG:32756 "},  // New South Wales
      {{-58.4, -34.6}, "EPSG:32721 "},  // Buenos Aires
      {{179.99, 10.0}, "EPSG:32660 "},  // the last zone
  };
  for (const auto& [lonlat, prefix] : cases) {
    ApiResult<GeoField> r =
        FieldFromGeoJson(Feature(json::array({Rectangle(lonlat.first, lonlat.second, 5, 5)})));
    ASSERT_TRUE(r.ok()) << prefix << r.error().ToString();
    EXPECT_EQ(r->projection.rfind(prefix, 0), 0u) << r->projection;
    EXPECT_NEAR(Length(r->field.boundary[0], r->field.boundary[1]), 5, 0.01) << prefix;
  }
}

TEST(FieldFromGeoJson, FurtherRingsAreObstaclesAndAltitudeIsIgnored) {
  json rings = json::array({Rectangle(11.0, 48.0, 24, 15), Rectangle(11.0001, 48.00003, 3, 6)});
  for (json& position : rings[0]) position.push_back(512.5);  // altitude
  ApiResult<GeoField> r = FieldFromGeoJson(Feature(rings));
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  ASSERT_EQ(r->field.obstacles.size(), 1u);
  EXPECT_EQ(r->field.obstacles[0].size(), 4u);
  EXPECT_NEAR(Length(r->field.obstacles[0][1], r->field.obstacles[0][2]), 6, 0.01);
  EXPECT_EQ(r->field.name, "");
}

TEST(FieldFromGeoJson, ManyThreadsGetTheSameField) {
  const json features[] = {Square(), Feature(json::array({Rectangle(-58.4, -34.6, 40, 20)})),
                           Feature(json::array({Rectangle(151.2, -33.9, 10, 30)}))};
  std::vector<GeoField> expected;
  for (const json& f : features) expected.push_back(*FieldFromGeoJson(f));
  std::vector<int> mismatches(4, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 30; ++i) {
        const int which = (i + t) % 3;
        ApiResult<GeoField> r = FieldFromGeoJson(features[which]);
        const GeoField& e = expected[which];
        if (!r.ok() || r->projection != e.projection || r->field.boundary != e.field.boundary) {
          ++mismatches[t];
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
}

// ---- one test per rule --------------------------------------------------------------------------

TEST(FieldFromGeoJsonRules, NotAnObject) {
  ExpectError(json::array({1, 2}), "");
}

TEST(FieldFromGeoJsonRules, TypeMissing) {
  json f = Square();
  f.erase("type");
  ExpectError(f, "/type");
}

TEST(FieldFromGeoJsonRules, TypeNotFeature) {
  json f = Square();
  f["type"] = "FeatureCollection";
  ExpectError(f, "/type");
}

TEST(FieldFromGeoJsonRules, BarePolygonIsNotAFeature) {
  ApiResult<GeoField> r = FieldFromGeoJson(Square()["geometry"]);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().pointer, "/type");
  EXPECT_NE(r.error().detail.find("\"Polygon\""), std::string::npos) << r.error().detail;
}

TEST(FieldFromGeoJsonRules, GeometryMissing) {
  json f = Square();
  f.erase("geometry");
  ExpectError(f, "/geometry");
}

TEST(FieldFromGeoJsonRules, GeometryNull) {
  json f = Square();
  f["geometry"] = nullptr;
  ExpectError(f, "/geometry");
}

TEST(FieldFromGeoJsonRules, GeometryNotAPolygonSaysWhichTypeItIs) {
  json f = Square();
  f["geometry"]["type"] = "MultiPolygon";
  f["geometry"]["coordinates"] = json::array({f["geometry"]["coordinates"]});
  ApiResult<GeoField> r = FieldFromGeoJson(f);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().pointer, "/geometry/type");
  EXPECT_NE(r.error().detail.find("MultiPolygon"), std::string::npos) << r.error().detail;
}

TEST(FieldFromGeoJsonRules, CoordinatesNotAnArray) {
  json f = Square();
  f["geometry"]["coordinates"] = "none";
  ExpectError(f, "/geometry/coordinates");
}

TEST(FieldFromGeoJsonRules, NoRing) {
  json f = Square();
  f["geometry"]["coordinates"] = json::array();
  ExpectError(f, "/geometry/coordinates");
}

TEST(FieldFromGeoJsonRules, RingNotAnArray) {
  json f = Square();
  f["geometry"]["coordinates"].push_back(7);
  ExpectError(f, "/geometry/coordinates/1");
}

TEST(FieldFromGeoJsonRules, RingWithFewerThanFourPositions) {
  json f = Square();
  json& ring = f["geometry"]["coordinates"][0];
  ring = json::array({ring[0], ring[1], ring[0]});
  ExpectError(f, "/geometry/coordinates/0");
}

TEST(FieldFromGeoJsonRules, RingNotClosed) {
  json f = Square();
  f["geometry"]["coordinates"][0][4] = f["geometry"]["coordinates"][0][3];
  ExpectError(f, "/geometry/coordinates/0/4");
}

TEST(FieldFromGeoJsonRules, PositionNotAnArray) {
  json f = Square();
  f["geometry"]["coordinates"][0][1] = 11.0;
  ExpectError(f, "/geometry/coordinates/0/1");
}

TEST(FieldFromGeoJsonRules, PositionWithFourNumbers) {
  json f = Square();
  f["geometry"]["coordinates"][0][2] = json::array({11.0, 48.0, 0, 0});
  ExpectError(f, "/geometry/coordinates/0/2");
}

TEST(FieldFromGeoJsonRules, PositionMemberNotANumber) {
  json f = Square();
  f["geometry"]["coordinates"][0][1][1] = "48";
  ExpectError(f, "/geometry/coordinates/0/1/1");
}

TEST(FieldFromGeoJsonRules, AltitudeNotANumber) {
  json f = Square();
  f["geometry"]["coordinates"][0][1].push_back(true);
  ExpectError(f, "/geometry/coordinates/0/1/2");
}

TEST(FieldFromGeoJsonRules, NonFiniteNumber) {
  json f = Square();
  f["geometry"]["coordinates"][0][2][0] = std::numeric_limits<double>::infinity();
  ExpectError(f, "/geometry/coordinates/0/2/0");
}

TEST(FieldFromGeoJsonRules, LongitudeOutOfRange) {
  json f = Feature(json::array({Rectangle(179.9999, 10, 30, 5)}));  // runs past 180
  ExpectError(f, "/geometry/coordinates/0/1/0");
}

TEST(FieldFromGeoJsonRules, LatitudeOutOfRange) {
  json f = Square();
  f["geometry"]["coordinates"][0][2][1] = 90.5;
  ExpectError(f, "/geometry/coordinates/0/2/1");
}

TEST(FieldFromGeoJsonRules, OutsideTheUtmRegion) {
  json f = Feature(json::array({Rectangle(20, 84.5, 10, 10)}));
  ApiResult<GeoField> r = FieldFromGeoJson(f);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().pointer, "/geometry/coordinates/0/0/1");
  EXPECT_NE(r.error().detail.find("UTM"), std::string::npos) << r.error().detail;
  ExpectError(Feature(json::array({Rectangle(20, -80.5, 10, 10)})), "/geometry/coordinates/0/0/1",
              StatusCode::kOutOfRange);
}

// A position read [lat, lon] (100 N does not exist) is refused, and the detail says to swap.
TEST(FieldFromGeoJsonRules, LatitudeBeyondNinetySuggestsSwapping) {
  json f = Feature(json::array({Rectangle(100.0, 10.0, 24, 15)}));
  for (json& position : f["geometry"]["coordinates"][0]) std::swap(position[0], position[1]);
  ApiResult<GeoField> r = FieldFromGeoJson(f);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().pointer, "/geometry/coordinates/0/0/1");
  EXPECT_NE(r.error().detail.find("[-90, 90]"), std::string::npos) << r.error().detail;
  EXPECT_NE(r.error().detail.find("[longitude, latitude]"), std::string::npos) << r.error().detail;
  // No hint when swapping would not help either.
  json g = Square();
  g["geometry"]["coordinates"][0][2][1] = 95;
  g["geometry"]["coordinates"][0][2][0] = 120;
  r = FieldFromGeoJson(g);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().detail.find("swap"), std::string::npos) << r.error().detail;
}

// Read naively, an edge from 179.9995 E to 179.9995 W runs 359.999 degrees round the globe.
TEST(FieldFromGeoJsonRules, RingAcrossTheAntimeridianIsRefused) {
  const json ring =
      json::array({json::array({179.9995, -17.0}), json::array({-179.9995, -17.0}),
                   json::array({-179.9995, -16.9995}), json::array({179.9995, -16.9995}),
                   json::array({179.9995, -17.0})});
  ApiResult<GeoField> r = FieldFromGeoJson(Feature(json::array({ring})));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().pointer, "/geometry/coordinates/0/1");
  EXPECT_EQ(r.error().code, StatusCode::kOutOfRange);
  EXPECT_NE(r.error().detail.find("antimeridian"), std::string::npos) << r.error().detail;
  // An obstacle ring is checked too; a field near (not across) the antimeridian is fine.
  const json near = Rectangle(179.99, -17.0, 24, 15);
  EXPECT_TRUE(FieldFromGeoJson(Feature(json::array({near}))).ok());
  ExpectError(Feature(json::array({near, ring})), "/geometry/coordinates/1/1",
              StatusCode::kOutOfRange);
}

json FarmField() {
  std::ifstream in(std::string(FURROW_SOURCE_DIR) + "/deploy/examples/farm-field.geojson");
  std::stringstream text;
  text << in.rdbuf();
  return json::parse(text.str());
}

TEST(FieldGeoJsonWarnings, FarmFieldAsExportedHasNone) {
  const json farm = FarmField();
  ApiResult<GeoField> r = FieldFromGeoJson(farm);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_TRUE(FieldGeoJsonWarnings(farm).empty());
}

// The farm field (11.48 E, 48.27 N) written [lat, lon]: a valid field in the Arabian Sea (UTM
// zone 39N), which nothing but the ring's winding tells from the real one.
TEST(FieldGeoJsonWarnings, FarmFieldWithSwappedPositionsIsFlagged) {
  json farm = FarmField();
  for (json& ring : farm["geometry"]["coordinates"]) {
    for (json& position : ring) std::swap(position[0], position[1]);
  }
  ApiResult<GeoField> r = FieldFromGeoJson(farm);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->projection.rfind("EPSG:32639 ", 0), 0u) << r->projection;
  const std::vector<GeoWarning> warnings = FieldGeoJsonWarnings(farm);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].pointer, "/geometry/coordinates/0");
  EXPECT_NE(warnings[0].detail.find("clockwise"), std::string::npos) << warnings[0].detail;
  EXPECT_NE(warnings[0].detail.find("UTM zone 39N"), std::string::npos) << warnings[0].detail;
  EXPECT_EQ(warnings[0].detail.find('\n'), std::string::npos);
}

TEST(FieldFromGeoJsonRules, PropertiesNotAnObject) {
  json f = Square();
  f["properties"] = json::array();
  ExpectError(f, "/properties");
}

TEST(FieldFromGeoJsonRules, NameNotAString) {
  json f = Square();
  f["properties"]["name"] = 12;
  ExpectError(f, "/properties/name");
}

TEST(FieldFromGeoJsonRules, NameTooLong) {
  json f = Square();
  f["properties"]["name"] = std::string(kMaxFieldNameLength + 1, 'x');
  ExpectError(f, "/properties/name", StatusCode::kOutOfRange);
}

TEST(FieldFromGeoJsonRules, SelfIntersectingBoundaryPointsAtRingZero) {
  json f = Square();
  json& ring = f["geometry"]["coordinates"][0];
  std::swap(ring[1], ring[2]);  // a bow-tie
  ExpectError(f, "/geometry/coordinates/0");
}

TEST(FieldFromGeoJsonRules, ObstacleOutsidePointsAtItsRing) {
  // The second obstacle (ring 2) lies 100 m east of the field.
  json rings = json::array({Rectangle(11.0, 48.0, 24, 15), Rectangle(11.0001, 48.00003, 3, 6),
                            Rectangle(11.002, 48.00003, 3, 6)});
  ExpectError(Feature(rings), "/geometry/coordinates/2");
}

TEST(FieldFromGeoJsonRules, TooManyVerticesPointsAtTheRings) {
  FieldLimits limits;
  limits.max_vertices = 3;
  ApiResult<GeoField> r = FieldFromGeoJson(Square(), limits);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().pointer, "/geometry/coordinates");
  EXPECT_EQ(r.error().code, StatusCode::kOutOfRange);
}

TEST(ProjectionHelpers, RejectBadInput) {
  EXPECT_FALSE(ProjectLonLat("EPSG:4326 +e0=0 +n0=0", 11, 48).ok());  // not UTM
  EXPECT_FALSE(ProjectLonLat("EPSG:32632", 11, 48).ok());
  EXPECT_FALSE(ProjectLonLat("EPSG:32632 +e0=1 +n0=2 extra", 11, 48).ok());
  EXPECT_FALSE(ProjectLonLat("EPSG:32632 +e0=1 +n0=2", std::nan(""), 48).ok());
  EXPECT_FALSE(ProjectLonLat("EPSG:32632 +e0=1 +n0=2", 11, 95).ok());
  EXPECT_FALSE(UnprojectToLonLat("EPSG:32632 +e0=1 +n0=2", Vec2(std::nan(""), 0)).ok());
  ApiResult<Vec2> p = ProjectLonLat("EPSG:32632 +e0=-3 +n0=4", 9, 0);  // central meridian
  ASSERT_TRUE(p.ok());
  EXPECT_NEAR(p->x(), 500003, 1e-6);
  EXPECT_NEAR(p->y(), -4, 1e-6);
}

// ---- missions -----------------------------------------------------------------------------------

// The paper's field (deploy/examples/paper-field.json: 24 m x 15 m, three obstacles, two of
// them on the boundary), posted in lon/lat near 11 E 48 N.
json PaperFeature() {
  const std::string projection = "EPSG:32632 +e0=649000 +n0=5318000";
  const std::vector<std::vector<Vec2>> rings = {
      {Vec2(0, 0), Vec2(24, 0), Vec2(24, 15), Vec2(0, 15)},
      {Vec2(6, 3), Vec2(9, 3), Vec2(9, 9), Vec2(6, 9)},
      {Vec2(0, 13.5), Vec2(6, 13.5), Vec2(6, 15), Vec2(0, 15)},
      {Vec2(6, 9), Vec2(12, 9), Vec2(12, 15), Vec2(6, 15)}};
  json coordinates = json::array();
  for (const auto& ring : rings) {
    json positions = json::array();
    for (const Vec2& p : ring) {
      auto ll = UnprojectToLonLat(projection, p + Vec2(100, 100));
      positions.push_back(json::array({ll->first, ll->second}));
    }
    positions.push_back(positions[0]);
    coordinates.push_back(std::move(positions));
  }
  return Feature(std::move(coordinates), {{"name", "paper-field"}});
}

struct Planned {
  GeoField geo;
  Mission mission;
  json document;
};

Planned PlanPaper() {
  Planned p;
  ApiResult<GeoField> geo = FieldFromGeoJson(PaperFeature());
  EXPECT_TRUE(geo.ok()) << geo.error().ToString();
  p.geo = *geo;
  PlanParams params;
  params.order = CellOrderMethod::kPaper;
  StatusOr<Mission> mission = Plan(p.geo.field, params);
  EXPECT_TRUE(mission.ok()) << mission.status().message();
  p.mission = *mission;
  MissionJsonOptions options;
  options.field = &p.geo.field;
  p.document = MissionToJson(p.mission, options);
  return p;
}

double SignedAreaOf(const json& ring) {
  double area2 = 0;
  for (std::size_t i = 0; i + 1 < ring.size(); ++i) {
    area2 += ring[i][0].get<double>() * ring[i + 1][1].get<double>() -
             ring[i + 1][0].get<double>() * ring[i][1].get<double>();
  }
  return area2 / 2;
}

// Whether segment b continues the run that segment a ends: the header's rule, restated.
bool Continues(const Segment& a, const Segment& b) {
  return a.type == b.type && a.kind == b.kind && a.cell == b.cell &&
         (b.start - a.end).norm() < 1e-6;
}

// The points a segment contributes to its run's line: a line's two ends, an arc's samples at most
// 0.1 m apart.
std::size_t PointCount(const Segment& s) {
  if (s.kind == SegmentKind::kLine) return 2;
  return std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(s.length_m / 0.1))) + 1;
}

// The segment features (from features[offset] on) tile the mission's segments in driving order,
// each a whole run, and each line is its segments' points with every joint once: checked point by
// point against the segments' own ends (lon/lat to 1e-7 degree, local metres to 0.1 mm).
void ExpectSegmentRuns(const json& features, std::size_t offset, const Mission& mission,
                       const std::string& projection) {
  const std::vector<Segment>& segments = mission.segments;
  std::size_t next = 0;
  for (std::size_t f = offset; f < features.size(); ++f) {
    const json& props = features[f]["properties"];
    const json& line = features[f]["geometry"]["coordinates"];
    ASSERT_EQ(features[f]["geometry"]["type"], "LineString");
    ASSERT_EQ(props["layer"], "segment");
    const std::size_t first = props["first_index"], last = props["last_index"];
    ASSERT_EQ(first, next) << "runs follow each other in driving order";
    ASSERT_LE(first, last);
    ASSERT_LT(last, segments.size());
    EXPECT_EQ(props["segments"], last - first + 1);
    EXPECT_EQ(props["type"], SegmentTypeName(segments[first].type));
    EXPECT_EQ(props["kind"], SegmentKindName(segments[first].kind));
    EXPECT_EQ(props["cell"], segments[first].cell);
    double length_m = 0;
    std::size_t points = 1, at = 0;
    for (std::size_t i = first; i <= last; ++i) {
      if (i > first) {
        EXPECT_TRUE(Continues(segments[i - 1], segments[i])) << "segment " << i;
      }
      length_m += segments[i].length_m;
      // The point where segment i starts (the joint, drawn once).
      ASSERT_LT(at, line.size());
      const Vec2 start = segments[i].start;
      if (projection.empty()) {
        EXPECT_NEAR(line[at][0].get<double>(), start.x(), 1e-4);
        EXPECT_NEAR(line[at][1].get<double>(), start.y(), 1e-4);
      } else {
        auto ll = UnprojectToLonLat(projection, start);
        ASSERT_TRUE(ll.ok());
        EXPECT_NEAR(line[at][0].get<double>(), ll->first, 0.6e-7) << "segment " << i;
        EXPECT_NEAR(line[at][1].get<double>(), ll->second, 0.6e-7) << "segment " << i;
      }
      at += PointCount(segments[i]) - 1;
      points += PointCount(segments[i]) - 1;
    }
    EXPECT_EQ(line.size(), points) << "feature " << f;
    EXPECT_NEAR(props["length_m"].get<double>(), length_m, 1e-9 * (1 + length_m));
    if (last + 1 < segments.size()) {
      EXPECT_FALSE(Continues(segments[last], segments[last + 1])) << "run " << f << " is whole";
    }
    next = last + 1;
  }
  EXPECT_EQ(next, segments.size()) << "the runs cover every segment";
}

TEST(MissionToGeoJson, FieldCellsAndOneFeaturePerRunInLonLat) {
  const Planned p = PlanPaper();
  ApiResult<json> r = MissionToGeoJson(p.document, p.geo.projection);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  const json& fc = *r;
  EXPECT_EQ(fc["type"], "FeatureCollection");
  EXPECT_EQ(fc["projection"], p.geo.projection);
  EXPECT_NE(fc["crs_note"].get<std::string>().find("WGS 84"), std::string::npos);
  const json& features = fc["features"];
  const std::size_t cells = p.mission.cells.size(), segments = p.mission.segments.size();
  ASSERT_GT(cells, 1u);
  ASSERT_GT(features.size(), 1 + cells);
  ASSERT_LT(features.size(), 1 + cells + segments) << "some consecutive pieces are merged";

  // The boundary's lon/lat box, from the posted feature.
  const json posted = PaperFeature()["geometry"]["coordinates"][0];
  double min_lon = 180, max_lon = -180, min_lat = 90, max_lat = -90;
  for (const json& q : posted) {
    min_lon = std::min(min_lon, q[0].get<double>());
    max_lon = std::max(max_lon, q[0].get<double>());
    min_lat = std::min(min_lat, q[1].get<double>());
    max_lat = std::max(max_lat, q[1].get<double>());
  }
  auto inside = [&](const json& q) {
    const double lon = q[0], lat = q[1];
    return lon >= min_lon - 1e-7 && lon <= max_lon + 1e-7 && lat >= min_lat - 1e-7 &&
           lat <= max_lat + 1e-7;
  };

  const json& field = features[0];
  EXPECT_EQ(field["properties"]["layer"], "field");
  EXPECT_EQ(field["properties"]["name"], "paper-field");
  const json& rings = field["geometry"]["coordinates"];
  ASSERT_EQ(rings.size(), 4u);
  for (std::size_t i = 0; i < rings.size(); ++i) {
    EXPECT_EQ(rings[i].front(), rings[i].back()) << "ring " << i << " is closed";
    EXPECT_EQ(SignedAreaOf(rings[i]) > 0, i == 0) << "RFC 7946 orientation of ring " << i;
  }
  for (std::size_t c = 0; c < cells; ++c) {
    const json& cell = features[1 + c];
    EXPECT_EQ(cell["geometry"]["type"], "Polygon");
    EXPECT_EQ(cell["properties"]["layer"], "cell");
    EXPECT_EQ(cell["properties"]["cell"], p.mission.cells[c].number);
    EXPECT_GT(SignedAreaOf(cell["geometry"]["coordinates"][0]), 0);
  }
  ExpectSegmentRuns(features, 1 + cells, p.mission, p.geo.projection);
  int outside = 0;
  for (std::size_t f = 1 + cells; f < features.size(); ++f) {
    for (const json& q : features[f]["geometry"]["coordinates"]) outside += !inside(q);
  }
  EXPECT_EQ(outside, 0);
  // Back in local metres, the first segment starts where the mission does (lon/lat to 1e-7 deg
  // is about 1 cm).
  const json& start = features[1 + cells]["geometry"]["coordinates"][0];
  ApiResult<Vec2> local = ProjectLonLat(p.geo.projection, start[0], start[1]);
  ASSERT_TRUE(local.ok());
  EXPECT_LT((*local - p.mission.segments[0].start).norm(), 0.01);
}

// The farm field (deploy/examples/farm-field.geojson, 7.5 ha free of a pond and a mast): its
// headland passes follow a curved boundary in many short pieces. None of them is a feature of
// its own: a headland feature under 0.5 m is a whole run (a pass that short), never a piece.
TEST(MissionToGeoJson, FarmFieldHasNoShortHeadlandPieces) {
  std::ifstream in(std::string(FURROW_SOURCE_DIR) + "/deploy/examples/farm-field.geojson");
  ASSERT_TRUE(in) << "deploy/examples/farm-field.geojson";
  ApiResult<GeoField> geo = FieldFromGeoJson(json::parse(in));
  ASSERT_TRUE(geo.ok()) << geo.error().ToString();
  // The passes as polylines, many short pieces each: a robot that turns on the spot keeps them
  // (a car's joins replace their corners with arcs).
  PlanParams params;
  params.robot.kinematics = Kinematics::kDifferential;
  StatusOr<Mission> mission = Plan(geo->field, params);
  ASSERT_TRUE(mission.ok()) << mission.status().message();
  MissionJsonOptions options;
  options.field = &geo->field;
  ApiResult<json> r = MissionToGeoJson(MissionToJson(*mission, options), geo->projection);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  const json& features = (*r)["features"];
  const std::size_t offset = 1 + mission->cells.size();
  ExpectSegmentRuns(features, offset, *mission, geo->projection);

  const std::vector<Segment>& segments = mission->segments;
  std::size_t headland_features = 0, short_headland_features = 0;
  for (std::size_t f = offset; f < features.size(); ++f) {
    const json& props = features[f]["properties"];
    if (props["type"] != "headland") continue;
    ++headland_features;
    if (props["length_m"].get<double>() >= 0.5) continue;
    ++short_headland_features;
    const std::size_t first = props["first_index"], last = props["last_index"];
    // A whole run: the segments either side are not headland pieces it could join.
    if (first > 0) {
      EXPECT_FALSE(Continues(segments[first - 1], segments[first])) << "feature " << f;
    }
    if (last + 1 < segments.size()) {
      EXPECT_FALSE(Continues(segments[last], segments[last + 1])) << "feature " << f;
    }
  }
  std::size_t headland_segments = 0;
  for (const Segment& s : segments) headland_segments += s.type == SegmentType::kHeadland;
  ASSERT_GT(headland_segments, 100u) << "the field's headland is drawn in many pieces";
  EXPECT_LT(headland_features * 10, headland_segments) << "they are merged into passes";
  std::cout << "farm field: " << segments.size() << " segments (" << headland_segments
            << " headland) in " << features.size() - offset << " segment features ("
            << headland_features << " headland, " << short_headland_features << " under 0.5 m)\n";
}

TEST(MissionToGeoJson, WithoutProjectionWritesLocalMetres) {
  const Planned p = PlanPaper();
  ApiResult<json> r = MissionToGeoJson(p.document, "");
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_FALSE(r->contains("projection"));
  EXPECT_NE((*r)["crs_note"].get<std::string>().find("local metric frame"), std::string::npos);
  const json& features = (*r)["features"];
  const json& start = features[1 + p.mission.cells.size()]["geometry"]["coordinates"][0];
  EXPECT_NEAR(start[0].get<double>(), p.mission.segments[0].start.x(), 1e-4);
  EXPECT_NEAR(start[1].get<double>(), p.mission.segments[0].start.y(), 1e-4);
  ExpectSegmentRuns(features, 1 + p.mission.cells.size(), p.mission, "");
}

TEST(MissionToGeoJson, WithoutFieldHasCellsAndSegmentsOnly) {
  Planned p = PlanPaper();
  p.document.erase("field");
  ApiResult<json> r = MissionToGeoJson(p.document, p.geo.projection);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ((*r)["features"][0]["properties"]["layer"], "cell");
  ExpectSegmentRuns((*r)["features"], p.mission.cells.size(), p.mission, p.geo.projection);
}

TEST(MissionToGeoJson, BadInputIsAnError) {
  Planned p = PlanPaper();
  ApiResult<json> bad_projection = MissionToGeoJson(p.document, "utm somewhere");
  ASSERT_FALSE(bad_projection.ok());
  EXPECT_EQ(bad_projection.error().pointer, "");
  p.document.erase("segments");
  ApiResult<json> bad_document = MissionToGeoJson(p.document, p.geo.projection);
  ASSERT_FALSE(bad_document.ok());
  EXPECT_EQ(bad_document.error().pointer, "/segments");
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(MissionPathCsv, OneRowPerPathSample) {
  const Planned p = PlanPaper();
  const std::vector<std::string> local = Lines(MissionPathCsv(p.document, ""));
  ASSERT_EQ(local.size(), p.document["path"].size() + 1);
  EXPECT_EQ(local[0], "i,x_m,y_m,speed_mps,segment_type");
  const PathSample& s1 = p.mission.path[1];
  char expected[128];
  std::snprintf(expected, sizeof expected, "1,%.4f,%.4f,%.4f,%s", s1.position.x(), s1.position.y(),
                s1.speed_mps, SegmentTypeName(p.mission.segments[s1.segment].type));
  EXPECT_EQ(local[2], expected);

  const std::vector<std::string> geo = Lines(MissionPathCsv(p.document, p.geo.projection));
  ASSERT_EQ(geo.size(), p.document["path"].size() + 1);
  EXPECT_EQ(geo[0], "i,x_m,y_m,speed_mps,segment_type,lon,lat");
  EXPECT_EQ(geo[2].rfind(local[2] + ",10.99", 0), 0u) << geo[2];
}

TEST(MissionPathCsv, BadInputGivesNothing) {
  const Planned p = PlanPaper();
  EXPECT_EQ(MissionPathCsv(p.document, "EPSG:1"), "");
  EXPECT_EQ(MissionPathCsv(json::object(), ""), "");
}

}  // namespace
}  // namespace furrow::api
