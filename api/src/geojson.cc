#include "api/geojson.h"

#include <proj.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <limits>
#include <map>
#include <optional>
#include <vector>

#include "engine/mission.h"
#include "engine/path.h"
#include "guard.h"

namespace furrow::api {

namespace {

using json = nlohmann::json;
using MaybeError = std::optional<ApiError>;

constexpr double kMaxUtmLatitudeDeg = 84;  // the UTM region: 80 S to 84 N
constexpr double kMinUtmLatitudeDeg = -80;
constexpr double kLonLatScale = 1e7;  // output lon/lat rounded to 1e-7 degrees (~1 cm)
static_assert(kLonLatDecimals == 7, "kLonLatScale is 10^kLonLatDecimals");
constexpr double kMetreScale = 1e4;        // output local metres rounded to 0.1 mm
constexpr double kArcStepM = 0.1;          // arcs drawn as chords of at most this length
constexpr double kJointToleranceM = 1e-6;  // segments this close at a joint continue a run
constexpr char kCoordinates[] = "/geometry/coordinates";

ApiError Error(std::string pointer, std::string detail,
               StatusCode code = StatusCode::kInvalidArgument) {
  return ApiError{code, std::move(pointer), std::move(detail)};
}

std::string Child(const std::string& pointer, std::size_t index) {
  return pointer + "/" + std::to_string(index);
}

std::string Quoted(const json& j) {
  return j.is_string() ? j.dump(-1, ' ', false, json::error_handler_t::replace)
                       : std::string(j.type_name());
}

double Round(double value, double scale) {
  const double r = std::round(value * scale) / scale;
  return r == 0 ? 0.0 : r;  // no "-0"
}

// ---- projection ------------------------------------------------------------------------------

struct UtmFrame {
  int epsg = 0;
  std::int64_t e0_m = 0, n0_m = 0;
};

bool IsUtmCode(int epsg) {
  return (epsg >= 32601 && epsg <= 32660) || (epsg >= 32701 && epsg <= 32760);
}

std::string FormatProjection(const UtmFrame& frame) {
  return "EPSG:" + std::to_string(frame.epsg) + " +e0=" + std::to_string(frame.e0_m) +
         " +n0=" + std::to_string(frame.n0_m);
}

// Reads "<prefix><integer>" at text[*pos...], advancing *pos.
bool ReadTagged(std::string_view text, std::size_t* pos, std::string_view prefix,
                std::int64_t* out) {
  if (text.substr(*pos, prefix.size()) != prefix) return false;
  const char* begin = text.data() + *pos + prefix.size();
  const char* end = text.data() + text.size();
  const auto [next, ec] = std::from_chars(begin, end, *out);
  if (ec != std::errc() || next == begin) return false;
  *pos = static_cast<std::size_t>(next - text.data());
  return true;
}

ApiResult<UtmFrame> ParseProjection(std::string_view text) {
  UtmFrame frame;
  std::size_t pos = 0;
  std::int64_t epsg = 0;
  if (!ReadTagged(text, &pos, "EPSG:", &epsg) || !ReadTagged(text, &pos, " +e0=", &frame.e0_m) ||
      !ReadTagged(text, &pos, " +n0=", &frame.n0_m) || pos != text.size() ||
      !IsUtmCode(static_cast<int>(epsg))) {
    return Error("", "projection \"" + std::string(text.substr(0, 100)) +
                         "\" is not \"EPSG:<UTM code> +e0=<m> +n0=<m>\"");
  }
  frame.epsg = static_cast<int>(epsg);
  return frame;
}

// This thread's PROJ context and its (lon, lat) -> (easting, northing) operations by EPSG code.
class ThreadProj {
 public:
  ThreadProj() = default;
  ThreadProj(const ThreadProj&) = delete;
  ThreadProj& operator=(const ThreadProj&) = delete;
  ~ThreadProj() {
    for (auto& [epsg, op] : ops_) proj_destroy(op);
    if (context_ != nullptr) proj_context_destroy(context_);
  }

  ApiResult<PJ*> ToUtm(int epsg) {
    if (auto it = ops_.find(epsg); it != ops_.end()) return it->second;
    if (context_ == nullptr) {
      context_ = proj_context_create();
      if (context_ == nullptr) return Failure("cannot create a PROJ context");
      proj_log_level(context_, PJ_LOG_NONE);  // errors are returned, not printed
    }
    const std::string target = "EPSG:" + std::to_string(epsg);
    PJ* raw = proj_create_crs_to_crs(context_, "EPSG:4326", target.c_str(), nullptr);
    if (raw == nullptr) return Failure("cannot create the transformation to " + target);
    // EPSG:4326 is latitude first; the normalised operation takes (lon, lat).
    PJ* op = proj_normalize_for_visualization(context_, raw);
    proj_destroy(raw);
    if (op == nullptr) return Failure("cannot normalise the transformation to " + target);
    ops_[epsg] = op;
    return op;
  }

 private:
  ApiError Failure(const std::string& what) {
    const int code = context_ == nullptr ? 0 : proj_context_errno(context_);
    std::string detail = what;
    if (code != 0) detail += std::string(": ") + proj_context_errno_string(context_, code);
    return Error("", detail, StatusCode::kInternal);
  }

  PJ_CONTEXT* context_ = nullptr;
  std::map<int, PJ*> ops_;
};

ThreadProj& Proj() {
  thread_local ThreadProj proj;
  return proj;
}

// Local metres <-> lon/lat through one UTM frame, on the calling thread.
class LocalFrame {
 public:
  static ApiResult<LocalFrame> Create(const UtmFrame& frame) {
    ApiResult<PJ*> op = Proj().ToUtm(frame.epsg);
    if (!op.ok()) return op.error();
    return LocalFrame(frame, *op);
  }

  // (easting, northing) of (lon, lat); nullopt if PROJ fails.
  std::optional<Vec2> ToUtm(double lon, double lat) const {
    const PJ_COORD out = proj_trans(op_, PJ_FWD, proj_coord(lon, lat, 0, 0));
    if (!std::isfinite(out.xy.x) || !std::isfinite(out.xy.y) || out.xy.x == HUGE_VAL) {
      return std::nullopt;
    }
    return Vec2(out.xy.x, out.xy.y);
  }
  std::optional<Vec2> ToLocal(double lon, double lat) const {
    std::optional<Vec2> utm = ToUtm(lon, lat);
    if (!utm) return std::nullopt;
    return Vec2(utm->x() - static_cast<double>(frame_.e0_m),
                utm->y() - static_cast<double>(frame_.n0_m));
  }
  std::optional<std::pair<double, double>> ToLonLat(const Vec2& local) const {
    const PJ_COORD in = proj_coord(local.x() + static_cast<double>(frame_.e0_m),
                                   local.y() + static_cast<double>(frame_.n0_m), 0, 0);
    const PJ_COORD out = proj_trans(op_, PJ_INV, in);
    if (!std::isfinite(out.lp.lam) || !std::isfinite(out.lp.phi) || out.lp.lam == HUGE_VAL) {
      return std::nullopt;
    }
    return std::make_pair(out.lp.lam, out.lp.phi);
  }

 private:
  LocalFrame(const UtmFrame& frame, PJ* op) : frame_(frame), op_(op) {}
  UtmFrame frame_;
  PJ* op_;  // owned by this thread's ThreadProj
};

ApiError ProjectionFailure(const std::string& pointer) {
  return Error(pointer, "PROJ cannot transform this position", StatusCode::kInternal);
}

// ---- GeoJSON input ---------------------------------------------------------------------------

std::string FormatDegrees(double degrees) {
  char text[32];
  std::snprintf(text, sizeof text, "%.7g", degrees);
  return text;
}

struct LonLatRing {
  std::vector<std::pair<double, double>> positions;  // without the closing repeat
};

MaybeError ReadCoordinate(const json& j, const std::string& pointer, double* out) {
  if (!j.is_number()) return Error(pointer, "must be a number, not " + Quoted(j));
  const double value = j.get<double>();
  if (!std::isfinite(value)) return Error(pointer, "must be a finite number");
  *out = value;
  return std::nullopt;
}

bool InUtmRegion(double lon, double lat) {
  return lon >= -180 && lon <= 180 && lat >= kMinUtmLatitudeDeg && lat <= kMaxUtmLatitudeDeg;
}

std::string SwappedHint(const json& position) {
  return "; GeoJSON positions are [longitude, latitude] (RFC 7946), and " +
         position.dump(-1, ' ', false, json::error_handler_t::replace) +
         " looks like [latitude, longitude]: swap them";
}

MaybeError ReadPosition(const json& j, const std::string& pointer, std::pair<double, double>* out) {
  if (!j.is_array() || j.size() < 2 || j.size() > 3) {
    return Error(pointer, j.is_array()
                              ? "a position must be [lon, lat] or [lon, lat, altitude], "
                                "not an array of " +
                                    std::to_string(j.size()) + " members"
                              : "a position must be an array [lon, lat], not " + Quoted(j));
  }
  double lon = 0, lat = 0, altitude = 0;
  if (MaybeError e = ReadCoordinate(j[0], Child(pointer, 0), &lon)) return e;
  if (MaybeError e = ReadCoordinate(j[1], Child(pointer, 1), &lat)) return e;
  if (j.size() == 3) {
    if (MaybeError e = ReadCoordinate(j[2], Child(pointer, 2), &altitude)) return e;
  }
  // A position read [lat, lon] fits once swapped: say so, since that is the likely mistake.
  const std::string swapped = InUtmRegion(lat, lon) ? SwappedHint(j) : "";
  if (lon < -180 || lon > 180) {
    return Error(Child(pointer, 0), "longitude must be within [-180, 180] degrees" + swapped);
  }
  if (lat < -90 || lat > 90) {
    return Error(Child(pointer, 1), "latitude must be within [-90, 90] degrees" + swapped);
  }
  if (!InUtmRegion(lon, lat)) {
    return Error(Child(pointer, 1),
                 "latitude lies outside the UTM region (80 S to 84 N), which the local frame "
                 "uses" +
                     swapped,
                 StatusCode::kOutOfRange);
  }
  *out = {lon, lat};
  return std::nullopt;
}

// An edge whose longitudes differ by more than 180 degrees crosses the antimeridian (RFC 7946
// asks writers to cut such a geometry in two); read naively it would span the globe the other
// way, and no single UTM frame holds both sides. Refused rather than guessed at.
MaybeError RejectAntimeridian(const LonLatRing& ring, const std::string& pointer) {
  const auto& p = ring.positions;  // closed: the last repeats the first
  for (std::size_t k = 1; k < p.size(); ++k) {
    if (std::abs(p[k].first - p[k - 1].first) > 180) {
      return Error(Child(pointer, k),
                   "the edge from position " + std::to_string(k - 1) +
                       " crosses the antimeridian (longitude " + FormatDegrees(p[k - 1].first) +
                       " to " + FormatDegrees(p[k].first) +
                       "): fields across the antimeridian are not supported",
                   StatusCode::kOutOfRange);
    }
  }
  return std::nullopt;
}

MaybeError ReadLinearRing(const json& j, const std::string& pointer, LonLatRing* out) {
  if (!j.is_array()) {
    return Error(pointer, "a linear ring must be an array of positions, not " + Quoted(j));
  }
  if (j.size() < 4) {
    return Error(pointer,
                 "a linear ring needs at least 4 positions (the first repeated at the "
                 "end), not " +
                     std::to_string(j.size()));
  }
  LonLatRing ring;
  ring.positions.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    std::pair<double, double> p;
    if (MaybeError e = ReadPosition(j[i], Child(pointer, i), &p)) return e;
    ring.positions.push_back(p);
  }
  if (ring.positions.back() != ring.positions.front()) {
    return Error(Child(pointer, j.size() - 1),
                 "the ring is not closed: its last position must equal its first");
  }
  if (MaybeError e = RejectAntimeridian(ring, pointer)) return e;
  ring.positions.pop_back();
  *out = std::move(ring);
  return std::nullopt;
}

// (lon, lat) of the boundary's area centroid (the vertex mean for a degenerate ring), computed
// relative to the first vertex to keep the cross products small.
std::pair<double, double> Centroid(const LonLatRing& ring) {
  const auto& p = ring.positions;
  const auto [ox, oy] = p.front();
  double area2 = 0, cx = 0, cy = 0, mx = 0, my = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double x0 = p[i].first - ox, y0 = p[i].second - oy;
    const double x1 = p[(i + 1) % p.size()].first - ox, y1 = p[(i + 1) % p.size()].second - oy;
    const double cross = x0 * y1 - x1 * y0;
    area2 += cross;
    cx += (x0 + x1) * cross;
    cy += (y0 + y1) * cross;
    mx += x0 / p.size();
    my += y0 / p.size();
  }
  if (std::abs(area2) < 1e-24) return {ox + mx, oy + my};
  return {ox + cx / (3 * area2), oy + cy / (3 * area2)};
}

int UtmCode(double lon, double lat) {
  const int zone = std::clamp(static_cast<int>(std::floor((lon + 180) / 6)) + 1, 1, 60);
  return (lat >= 0 ? 32600 : 32700) + zone;
}

// Native field pointers into the GeoJSON rings: /boundary... -> /geometry/coordinates/0...,
// /obstacles/N... -> /geometry/coordinates/N+1..., whole-field ("" or /obstacles) -> the rings.
std::string GeoPointer(const std::string& native) {
  constexpr std::string_view kBoundary = "/boundary", kObstacles = "/obstacles/";
  if (native.rfind(kBoundary, 0) == 0) {
    return std::string(kCoordinates) + "/0" + native.substr(kBoundary.size());
  }
  if (native.rfind(kObstacles, 0) == 0) {
    const std::size_t start = kObstacles.size();
    const std::size_t end = native.find('/', start);
    const std::string number = native.substr(start, end - start);
    std::size_t n = 0;
    const auto [ptr, ec] = std::from_chars(number.data(), number.data() + number.size(), n);
    if (ec == std::errc() && ptr == number.data() + number.size() && !number.empty()) {
      return Child(kCoordinates, n + 1) + (end == std::string::npos ? "" : native.substr(end));
    }
  }
  return kCoordinates;
}

ApiResult<GeoField> FieldFromGeoJsonImpl(const json& j, const FieldLimits& limits) {
  if (!j.is_object()) return Error("", "a GeoJSON Feature must be a JSON object, not " + Quoted(j));
  auto type = j.find("type");
  if (type == j.end()) return Error("/type", "missing required member");
  if (*type != "Feature") {
    std::string detail = "must be \"Feature\", not " + Quoted(*type);
    if (*type == "Polygon") detail += " (wrap the Polygon in a Feature)";
    return Error("/type", detail);
  }
  GeoField out;
  if (auto properties = j.find("properties"); properties != j.end() && !properties->is_null()) {
    if (!properties->is_object()) {
      return Error("/properties", "must be an object or null, not " + Quoted(*properties));
    }
    if (auto name = properties->find("name"); name != properties->end()) {
      ApiResult<std::string> valid = NameFromJson(*name, "/properties/name", kFieldNameRule);
      if (!valid.ok()) return valid.error();
      out.field.name = *valid;
    }
  }
  auto geometry = j.find("geometry");
  if (geometry == j.end()) return Error("/geometry", "missing required member");
  if (!geometry->is_object()) {
    return Error("/geometry", "must be a Polygon geometry object, not " + Quoted(*geometry));
  }
  auto geometry_type = geometry->find("type");
  if (geometry_type == geometry->end()) return Error("/geometry/type", "missing required member");
  if (*geometry_type != "Polygon") {
    return Error("/geometry/type", "must be \"Polygon\", not " + Quoted(*geometry_type));
  }
  auto coordinates = geometry->find("coordinates");
  if (coordinates == geometry->end()) return Error(kCoordinates, "missing required member");
  if (!coordinates->is_array() || coordinates->empty()) {
    return Error(kCoordinates,
                 coordinates->is_array()
                     ? std::string("a Polygon needs at least one ring (the boundary)")
                     : "must be an array of linear rings, not " + Quoted(*coordinates));
  }
  std::vector<LonLatRing> rings(coordinates->size());
  for (std::size_t i = 0; i < coordinates->size(); ++i) {
    if (MaybeError e = ReadLinearRing((*coordinates)[i], Child(kCoordinates, i), &rings[i])) {
      return *e;
    }
  }

  const auto [centre_lon, centre_lat] = Centroid(rings[0]);
  UtmFrame frame;
  frame.epsg = UtmCode(centre_lon, centre_lat);
  ApiResult<LocalFrame> local = LocalFrame::Create(frame);
  if (!local.ok()) return local.error();
  std::vector<Ring> utm(rings.size());
  for (std::size_t r = 0; r < rings.size(); ++r) {
    for (std::size_t k = 0; k < rings[r].positions.size(); ++k) {
      const auto& [lon, lat] = rings[r].positions[k];
      std::optional<Vec2> p = local->ToUtm(lon, lat);
      if (!p) return ProjectionFailure(Child(Child(kCoordinates, r), k));
      utm[r].push_back(*p);
    }
  }
  double min_e = std::numeric_limits<double>::infinity(), min_n = min_e;
  for (const Vec2& p : utm[0]) {
    min_e = std::min(min_e, p.x());
    min_n = std::min(min_n, p.y());
  }
  frame.e0_m = static_cast<std::int64_t>(std::floor(min_e));
  frame.n0_m = static_cast<std::int64_t>(std::floor(min_n));
  const Vec2 origin(static_cast<double>(frame.e0_m), static_cast<double>(frame.n0_m));
  for (std::size_t r = 0; r < utm.size(); ++r) {
    Ring ring;
    ring.reserve(utm[r].size());
    for (const Vec2& p : utm[r]) ring.push_back(p - origin);
    if (r == 0) {
      out.field.boundary = std::move(ring);
    } else {
      out.field.obstacles.push_back(std::move(ring));
    }
  }
  StatusOr<ValidField> valid = ValidateField(out.field, limits);
  if (!valid.ok()) {
    ApiError e = FieldErrorFromStatus(valid.status());
    e.pointer = GeoPointer(e.pointer);
    return e;
  }
  out.projection = FormatProjection(frame);
  return out;
}

// Twice the ring's signed area in degrees squared: positive counter-clockwise (lon east, lat
// north).
double SignedArea2(const LonLatRing& ring) {
  const auto& p = ring.positions;
  const auto [ox, oy] = p.front();
  double area2 = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& [x0, y0] = p[i];
    const auto& [x1, y1] = p[(i + 1) % p.size()];
    area2 += (x0 - ox) * (y1 - oy) - (x1 - ox) * (y0 - oy);
  }
  return area2;
}

// ---- GeoJSON and CSV output ------------------------------------------------------------------

// Writes local points as output positions: [lon, lat] with a projection, [x, y] without.
class PositionWriter {
 public:
  static ApiResult<PositionWriter> Create(std::string_view projection) {
    if (projection.empty()) return PositionWriter(std::nullopt);
    ApiResult<UtmFrame> frame = ParseProjection(projection);
    if (!frame.ok()) return frame.error();
    ApiResult<LocalFrame> local = LocalFrame::Create(*frame);
    if (!local.ok()) return local.error();
    return PositionWriter(*local);
  }

  bool projected() const { return frame_.has_value(); }

  // nullopt only when PROJ fails.
  std::optional<std::pair<double, double>> LonLat(const Vec2& p) const {
    std::optional<std::pair<double, double>> ll = frame_->ToLonLat(p);
    if (!ll) return std::nullopt;
    return std::make_pair(Round(ll->first, kLonLatScale), Round(ll->second, kLonLatScale));
  }

  std::optional<json> Position(const Vec2& p) const {
    if (!frame_) return json::array({Round(p.x(), kMetreScale), Round(p.y(), kMetreScale)});
    std::optional<std::pair<double, double>> ll = LonLat(p);
    if (!ll) return std::nullopt;
    return json::array({ll->first, ll->second});
  }

 private:
  explicit PositionWriter(std::optional<LocalFrame> frame) : frame_(std::move(frame)) {}
  std::optional<LocalFrame> frame_;
};

ApiResult<json> Positions(const PositionWriter& writer, const std::vector<Vec2>& points) {
  json out = json::array();
  for (const Vec2& p : points) {
    std::optional<json> position = writer.Position(p);
    if (!position) return ProjectionFailure("");
    out.push_back(std::move(*position));
  }
  return out;
}

// A closed linear ring, counter-clockwise or clockwise as asked.
ApiResult<json> LinearRing(const PositionWriter& writer, Ring ring, bool counter_clockwise) {
  if ((SignedArea(ring) > 0) != counter_clockwise) std::reverse(ring.begin(), ring.end());
  if (!ring.empty()) ring.push_back(ring.front());
  return Positions(writer, ring);
}

// A polygon's coordinates: the boundary, then the holes.
ApiResult<json> PolygonRings(const PositionWriter& writer, const Ring& outer,
                             const std::vector<Ring>& holes) {
  json rings = json::array();
  ApiResult<json> boundary = LinearRing(writer, outer, true);
  if (!boundary.ok()) return boundary;
  rings.push_back(std::move(*boundary));
  for (const Ring& hole : holes) {
    ApiResult<json> ring = LinearRing(writer, hole, false);
    if (!ring.ok()) return ring;
    rings.push_back(std::move(*ring));
  }
  return rings;
}

ApiResult<json> PolygonFeature(const PositionWriter& writer, const Ring& outer,
                               const std::vector<Ring>& holes, json properties) {
  ApiResult<json> rings = PolygonRings(writer, outer, holes);
  if (!rings.ok()) return rings;
  return json{{"type", "Feature"},
              {"geometry", {{"type", "Polygon"}, {"coordinates", std::move(*rings)}}},
              {"properties", std::move(properties)}};
}

// What a collection's coordinates are (RFC 7946 dropped `crs`).
void SetCrsNote(const PositionWriter& writer, std::string_view projection, json* collection) {
  if (writer.projected()) {
    (*collection)["projection"] = std::string(projection);
    (*collection)["crs_note"] = "WGS 84 longitude/latitude (RFC 7946)";
  } else {
    (*collection)["crs_note"] = "local metric frame of the field: x east, y north, metres";
  }
}

std::vector<Vec2> SegmentPoints(const Segment& segment) {
  if (segment.kind == SegmentKind::kLine) return {segment.start, segment.end};
  const int pieces = std::max(1, static_cast<int>(std::ceil(segment.length_m / kArcStepM)));
  std::vector<Vec2> points;
  points.reserve(pieces + 1);
  for (int i = 0; i <= pieces; ++i)
    points.push_back(segment.PointAt(segment.length_m * i / pieces));
  return points;
}

// Whether `next` continues the run that `last` ends: same type, kind and cell, starting where
// `last` ends (the planner's joints coincide exactly; the tolerance only absorbs an arc end's
// rounding, far below the output's 1 cm).
bool ContinuesRun(const Segment& last, const Segment& next) {
  return next.type == last.type && next.kind == last.kind && next.cell == last.cell &&
         (next.start - last.end).norm() <= kJointToleranceM;
}

// The LineString feature of the run of consecutive segments that ContinuesRun() joins from
// segments[*first]: the points of each segment in order, a joint drawn once. *first moves past
// the run.
ApiResult<json> SegmentRunFeature(const PositionWriter& writer,
                                  const std::vector<Segment>& segments, std::size_t* first_index) {
  const std::size_t first = *first_index;
  std::vector<Vec2> points = SegmentPoints(segments[first]);
  double length_m = segments[first].length_m;
  std::size_t last = first;
  while (last + 1 < segments.size() && ContinuesRun(segments[last], segments[last + 1])) {
    ++last;
    const std::vector<Vec2> more = SegmentPoints(segments[last]);
    points.insert(points.end(), more.begin() + 1, more.end());
    length_m += segments[last].length_m;
  }
  *first_index = last + 1;
  ApiResult<json> line = Positions(writer, points);
  if (!line.ok()) return line;
  const Segment& s = segments[first];
  return json{{"type", "Feature"},
              {"geometry", {{"type", "LineString"}, {"coordinates", std::move(*line)}}},
              {"properties",
               {{"layer", "segment"},
                {"type", SegmentTypeName(s.type)},
                {"kind", SegmentKindName(s.kind)},
                {"cell", s.cell},
                {"first_index", first},
                {"last_index", last},
                {"segments", last - first + 1},
                {"length_m", length_m}}}};
}

// Appends value rounded to `decimals` places (no "-0"), the digits printf's %.*f writes for
// Round(value): the rounded value is a whole number of 10^-decimals, written with integer
// conversions, several times faster (the CSV of a whole-field path has millions of numbers).
void AppendFixed(std::string* out, double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  const double units = std::round(value * scale);
  char digits[64];
  if (!(std::abs(units) < 1e15)) {  // beyond exact integers (never a position): printf
    std::snprintf(digits, sizeof digits, "%.*f", decimals, Round(value, scale));
    *out += digits;
    return;
  }
  long long whole = static_cast<long long>(units);
  if (whole < 0) {
    *out += '-';
    whole = -whole;
  }
  const std::size_t n = std::to_chars(digits, digits + sizeof digits, whole).ptr - digits;
  const std::size_t fraction = static_cast<std::size_t>(decimals);
  if (n <= fraction) {
    *out += "0.";
    out->append(fraction - n, '0');
    out->append(digits, n);
  } else {
    out->append(digits, n - fraction);
    *out += '.';
    out->append(digits + n - fraction, fraction);
  }
}

// `"key":` followed by the value, as json::dump writes an object member.
void AppendMember(std::string* out, const std::string& key, const json& value) {
  *out += json(key).dump();
  *out += ':';
  *out += value.dump();
}

// The FeatureCollection of MissionToGeoJson, one feature per piece. Its members in the order
// json::dump writes them (sorted): crs_note, features, field_name, projection, type.
class GeoJsonWriter : public MissionTextWriter {
 public:
  GeoJsonWriter(Mission mission, std::optional<Field> field, std::string projection)
      : mission_(std::move(mission)),
        field_(std::move(field)),
        projection_(std::move(projection)) {}

  BodyStep Next(std::string* out) override {
    // PROJ's objects belong to the calling thread: the writer is made for each piece.
    ApiResult<PositionWriter> writer = PositionWriter::Create(projection_);
    if (!writer.ok()) return BodyStep::kFailed;
    if (!started_) {
      started_ = true;
      *out += '{';
      AppendMember(out, "crs_note",
                   writer->projected()
                       ? "WGS 84 longitude/latitude (RFC 7946)"
                       : "local metric frame of the field: x east, y north, metres");
      *out += ",\"features\":[";
    }
    std::optional<ApiResult<json>> feature = NextFeature(*writer);
    if (!feature) {
      *out += "],";
      AppendMember(out, "field_name", mission_.field_name);
      if (writer->projected()) {
        *out += ',';
        AppendMember(out, "projection", projection_);
      }
      *out += ",\"type\":\"FeatureCollection\"}";
      return BodyStep::kDone;
    }
    if (!feature->ok()) return BodyStep::kFailed;
    if (features_written_++ > 0) *out += ',';
    *out += (*feature)->dump();
    return BodyStep::kMore;
  }

 private:
  // The field, the cells, then the segment runs; nullopt after the last.
  std::optional<ApiResult<json>> NextFeature(const PositionWriter& writer) {
    if (field_ && !field_written_) {
      field_written_ = true;
      return PolygonFeature(writer, field_->boundary, field_->obstacles,
                            {{"layer", "field"}, {"name", field_->name}});
    }
    if (next_cell_ < mission_.cells.size()) {
      const Cell& cell = mission_.cells[next_cell_++];
      return PolygonFeature(writer, cell.polygon.outer, cell.polygon.holes,
                            {{"layer", "cell"}, {"cell", cell.number}, {"area_m2", cell.area_m2}});
    }
    if (next_segment_ < mission_.segments.size()) {
      return SegmentRunFeature(writer, mission_.segments, &next_segment_);
    }
    return std::nullopt;
  }

  const Mission mission_;
  const std::optional<Field> field_;
  const std::string projection_;
  bool started_ = false;
  bool field_written_ = false;
  std::size_t next_cell_ = 0;
  std::size_t next_segment_ = 0;
  std::size_t features_written_ = 0;
};

// The CSV of MissionPathCsv, a window of the path's samples a piece: furrowd holds that window,
// never the whole path.
class PathCsvWriter : public MissionTextWriter {
 public:
  static constexpr std::size_t kRowsPerPiece = 1024;

  PathCsvWriter(Mission mission, std::string projection)
      : mission_(std::move(mission)),
        projection_(std::move(projection)),
        samples_(mission_.segments, mission_.params.robot, mission_.params.sample_step_m) {}

  BodyStep Next(std::string* out) override {
    ApiResult<PositionWriter> writer = PositionWriter::Create(projection_);
    if (!writer.ok()) return BodyStep::kFailed;
    if (!started_) {
      started_ = true;
      *out += writer->projected() ? "i,x_m,y_m,speed_mps,segment_type,lon,lat\n"
                                  : "i,x_m,y_m,speed_mps,segment_type\n";
    }
    std::size_t index = samples_.given();
    if (!samples_.Next(kRowsPerPiece, &window_)) return BodyStep::kDone;
    out->reserve(out->size() + window_.size() * (writer->projected() ? 72 : 48));
    char digits[24];
    for (const PathSample& s : window_) {
      out->append(digits, std::to_chars(digits, digits + sizeof digits, index++).ptr);
      *out += ',';
      AppendFixed(out, s.position.x(), 4);
      *out += ',';
      AppendFixed(out, s.position.y(), 4);
      *out += ',';
      AppendFixed(out, s.speed_mps, 4);
      *out += ',';
      *out += SegmentTypeName(mission_.segments[s.segment].type);
      if (writer->projected()) {
        std::optional<std::pair<double, double>> ll = writer->LonLat(s.position);
        if (!ll) return BodyStep::kFailed;
        *out += ',';
        AppendFixed(out, ll->first, kLonLatDecimals);
        *out += ',';
        AppendFixed(out, ll->second, kLonLatDecimals);
      }
      *out += '\n';
    }
    return BodyStep::kMore;
  }

 private:
  const Mission mission_;  // its segments; the samples come from samples_
  const std::string projection_;
  PathWindowSampler samples_;
  std::vector<PathSample> window_;
  bool started_ = false;
};

ApiResult<std::unique_ptr<MissionTextWriter>> NewGeoJsonWriterImpl(const json& document,
                                                                   std::string_view projection) {
  MissionDecodeOptions segments_only;
  segments_only.sample_path = false;
  ApiResult<Mission> mission = MissionFromJson(document, segments_only);
  if (!mission.ok()) return mission.error();
  std::optional<Field> field;
  if (auto it = document.find("field"); it != document.end()) {
    ApiResult<Field> decoded = FieldFromJsonUnchecked(*it);
    if (!decoded.ok()) {
      ApiError e = decoded.error();
      e.pointer = "/field" + e.pointer;
      return e;
    }
    field = std::move(*decoded);
  }
  // The projection is checked once here; the pieces make their own writers from it.
  ApiResult<PositionWriter> writer = PositionWriter::Create(projection);
  if (!writer.ok()) return writer.error();
  return std::unique_ptr<MissionTextWriter>(
      new GeoJsonWriter(std::move(*mission), std::move(field), std::string(projection)));
}

ApiResult<json> AreasToGeoJsonImpl(const std::vector<GeoJsonArea>& areas,
                                   std::string_view projection) {
  ApiResult<PositionWriter> writer = PositionWriter::Create(projection);
  if (!writer.ok()) return writer.error();
  json features = json::array();
  for (const GeoJsonArea& area : areas) {
    json polygons = json::array();
    for (const Polygon& polygon : area.polygons) {
      ApiResult<json> rings = PolygonRings(*writer, polygon.outer, polygon.holes);
      if (!rings.ok()) return rings;
      polygons.push_back(std::move(*rings));
    }
    features.push_back(
        {{"type", "Feature"},
         {"geometry", {{"type", "MultiPolygon"}, {"coordinates", std::move(polygons)}}},
         {"properties", area.properties}});
  }
  json out = {{"type", "FeatureCollection"}, {"features", std::move(features)}};
  SetCrsNote(*writer, projection, &out);
  return out;
}

ApiResult<std::unique_ptr<MissionTextWriter>> NewPathCsvWriterImpl(const json& document,
                                                                   std::string_view projection) {
  MissionDecodeOptions segments_only;
  segments_only.sample_path = false;
  ApiResult<Mission> mission = MissionFromJson(document, segments_only);
  if (!mission.ok()) return mission.error();
  ApiResult<PositionWriter> writer = PositionWriter::Create(projection);
  if (!writer.ok()) return writer.error();
  return std::unique_ptr<MissionTextWriter>(
      new PathCsvWriter(std::move(*mission), std::string(projection)));
}

// Every piece of `writer`; false when a piece failed.
bool Drain(MissionTextWriter& writer, std::string* out) {
  for (;;) {
    const BodyStep step = writer.Next(out);
    if (step != BodyStep::kMore) return step == BodyStep::kDone;
  }
}

}  // namespace

ApiResult<GeoField> FieldFromGeoJson(const json& feature, const FieldLimits& limits) {
  return GuardExceptions("internal error", [&] { return FieldFromGeoJsonImpl(feature, limits); });
}

std::vector<GeoWarning> FieldGeoJsonWarnings(const json& feature) {
  std::vector<GeoWarning> warnings;
  if (!feature.is_object()) return warnings;
  auto geometry = feature.find("geometry");
  if (geometry == feature.end() || !geometry->is_object()) return warnings;
  auto coordinates = geometry->find("coordinates");
  if (coordinates == geometry->end() || !coordinates->is_array() || coordinates->empty()) {
    return warnings;
  }
  const std::string pointer = Child(kCoordinates, 0);
  LonLatRing boundary;
  if (ReadLinearRing((*coordinates)[0], pointer, &boundary) || SignedArea2(boundary) >= 0) {
    return warnings;
  }
  // Swapping the axes mirrors a ring, so a counter-clockwise ring read [lat, lon] runs clockwise.
  const auto [lon, lat] = Centroid(boundary);
  const int epsg = UtmCode(lon, lat);
  warnings.push_back(
      {pointer,
       "the boundary runs clockwise, but RFC 7946 outer rings run counter-clockwise: "
       "if its positions are [latitude, longitude], the field lies in the wrong place "
       "(as read: around longitude " +
           FormatDegrees(lon) + ", latitude " + FormatDegrees(lat) + ", UTM zone " +
           std::to_string(epsg % 100) + (epsg < 32700 ? "N" : "S") +
           "); then swap them and post the field again"});
  return warnings;
}

ApiResult<std::unique_ptr<MissionTextWriter>> NewMissionGeoJsonWriter(const json& mission_document,
                                                                      std::string_view projection) {
  return GuardExceptions("internal error",
                         [&] { return NewGeoJsonWriterImpl(mission_document, projection); });
}

ApiResult<std::unique_ptr<MissionTextWriter>> NewMissionPathCsvWriter(const json& mission_document,
                                                                      std::string_view projection) {
  return GuardExceptions("internal error",
                         [&] { return NewPathCsvWriterImpl(mission_document, projection); });
}

ApiResult<json> MissionToGeoJson(const json& mission_document, std::string_view projection) {
  return GuardExceptions("internal error", [&]() -> ApiResult<json> {
    ApiResult<std::unique_ptr<MissionTextWriter>> writer =
        NewGeoJsonWriterImpl(mission_document, projection);
    if (!writer.ok()) return writer.error();
    std::string text;
    if (!Drain(**writer, &text)) return ProjectionFailure("");
    return json::parse(text);
  });
}

ApiResult<json> AreasToGeoJson(const std::vector<GeoJsonArea>& areas, std::string_view projection) {
  return GuardExceptions("internal error", [&] { return AreasToGeoJsonImpl(areas, projection); });
}

std::string MissionPathCsv(const json& mission_document, std::string_view projection) {
  try {
    ApiResult<std::unique_ptr<MissionTextWriter>> writer =
        NewPathCsvWriterImpl(mission_document, projection);
    std::string csv;
    if (!writer.ok() || !Drain(**writer, &csv)) return "";
    return csv;
  } catch (const std::exception&) {
    return "";
  }
}

ApiResult<Vec2> ProjectLonLat(std::string_view projection, double lon, double lat) {
  return GuardExceptions("internal error", [&]() -> ApiResult<Vec2> {
    ApiResult<UtmFrame> frame = ParseProjection(projection);
    if (!frame.ok()) return frame.error();
    if (!std::isfinite(lon) || !std::isfinite(lat) || lon < -180 || lon > 180 || lat < -90 ||
        lat > 90) {
      return Error("", "(lon, lat) must be finite, within [-180, 180] x [-90, 90] degrees");
    }
    ApiResult<LocalFrame> local = LocalFrame::Create(*frame);
    if (!local.ok()) return local.error();
    std::optional<Vec2> p = local->ToLocal(lon, lat);
    if (!p) return ProjectionFailure("");
    return *p;
  });
}

ApiResult<std::pair<double, double>> UnprojectToLonLat(std::string_view projection, Vec2 local) {
  return GuardExceptions("internal error", [&]() -> ApiResult<std::pair<double, double>> {
    ApiResult<UtmFrame> frame = ParseProjection(projection);
    if (!frame.ok()) return frame.error();
    if (!std::isfinite(local.x()) || !std::isfinite(local.y())) {
      return Error("", "the local point must be finite");
    }
    ApiResult<LocalFrame> op = LocalFrame::Create(*frame);
    if (!op.ok()) return op.error();
    std::optional<std::pair<double, double>> ll = op->ToLonLat(local);
    if (!ll) return ProjectionFailure("");
    return *ll;
  });
}

}  // namespace furrow::api
