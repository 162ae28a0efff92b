// GeoJSON (RFC 7946) fields and missions, and the projection between WGS 84 longitude/latitude
// and a field's local metric frame.
//
// Contract: nothing here throws; fallible calls return an ApiResult (codec.h) whose error has an
// RFC 6901 pointer into the input document.
//
// The projection string, kept with a field posted as GeoJSON, reads
//   "EPSG:<code> +e0=<E> +n0=<N>"     e.g. "EPSG:32632 +e0=649187 +n0=5318235"
// <code> is the WGS 84 / UTM zone CRS (32601..32660 north, 32701..32760 south) and (E, N) the
// local frame's origin in it, whole metres: local (x, y) = (easting - E, northing - N), so X is
// the grid's east and Y its north (they differ from true east and north by the grid convergence,
// under 3.5 degrees inside the UTM region). The zone is the standard 6-degree zone of the
// boundary's centroid longitude (the Norway and Svalbard exceptions are not applied: the
// projection stays valid a few degrees outside its zone), north or south by the centroid's
// latitude; the origin is the boundary's bounding-box minimum, rounded down to whole metres.
// Fields must lie inside the UTM region, 80 S to 84 N. A field straddling the antimeridian is not
// supported: an edge whose longitudes differ by more than 180 degrees is refused.
//
// Thread safety: every function may run on many threads at once. PROJ contexts are not
// thread-safe, so each thread gets its own context and transformations on first use (a few
// milliseconds), kept for reuse and destroyed when the thread exits.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "api/codec.h"
#include "api/http.h"
#include "engine/field.h"
#include "engine/geometry.h"

namespace furrow::api {

struct GeoField {
  Field field;             // local metres; rings without the closing repeat, as given otherwise
  std::string projection;  // see above
};

// Decodes a GeoJSON Feature whose geometry is a Polygon in WGS 84 [lon, lat] (an optional third
// number, the altitude, is ignored): the first ring is the boundary, further rings obstacles;
// properties.name (optional string, at most kMaxFieldNameLength characters) becomes the field's
// name; other properties and foreign members are ignored. Strict: `type` must be "Feature"
// (/type), `geometry` an object of type "Polygon" (/geometry/type), every ring an array of at
// least 4 positions whose last repeats the first (/geometry/coordinates/N[/K]), every position
// 2 or 3 finite numbers with lon in [-180, 180] and lat in [-90, 90] and inside the UTM region
// (/geometry/coordinates/N/K/0 or /1; the detail suggests swapping a position that fits when
// read [lat, lon]), no edge crossing the antimeridian (kOutOfRange at the edge's second position:
// unsupported, see above). The field is then projected (see above) and checked with
// furrow::ValidateField(field, limits); its errors point into the rings: boundary vertex K at
// /geometry/coordinates/0/K, obstacle N at /geometry/coordinates/N+1, whole-field limits at
// /geometry/coordinates (the details quote local metres).
ApiResult<GeoField> FieldFromGeoJson(const nlohmann::json& feature, const FieldLimits& limits = {});

// Something to check about an accepted field: a pointer into the Feature and a one-line detail.
struct GeoWarning {
  std::string pointer;
  std::string detail;
};

// Warnings about a Feature that FieldFromGeoJson() accepts (none for one it refuses): a boundary
// running clockwise, against RFC 7946's counter-clockwise outer rings, gets one at
// /geometry/coordinates/0 saying where the field lies as read. Positions written [lat, lon] by
// mistake mirror the ring, and when both numbers are below 90 nothing else in the data tells the
// two readings apart; RFC 7946 asks readers not to refuse clockwise rings, so this is a warning.
std::vector<GeoWarning> FieldGeoJsonWarnings(const nlohmann::json& feature);

// A mission document (MissionToJson's output, decoded with MissionFromJson; `field` optional) as
// a GeoJSON FeatureCollection, in this order:
//  - the field, when the document has `field`: a Polygon, boundary then obstacles, properties
//    {"layer": "field", "name"};
//  - each cell: a Polygon, properties {"layer": "cell", "cell", "area_m2"};
//  - the segments in driving order as LineStrings, one per run: consecutive segments of the same
//    type, kind and cell, each starting where the one before ends (a headland pass of many short
//    pieces, a turn's arcs), make one feature; properties {"layer": "segment", "type", "kind",
//    "cell", "first_index", "last_index" (the run's segments, indices into the document's
//    `segments`), "segments" (how many), "length_m" (their summed length)}. Its line is the
//    run's segments' points in order (a line's two ends; an arc sampled every at most 0.1 m),
//    each joint once. The runs cover every segment once, in order.
// Rings are closed and oriented as RFC 7946 asks (outer counter-clockwise, holes clockwise).
// With a projection the coordinates are [lon, lat] rounded to 1e-7 degrees, and the collection
// has "projection" and "crs_note": "WGS 84 longitude/latitude (RFC 7946)". With projection ""
// they are the local [x, y] metres rounded to 0.1 mm, which is not WGS 84: "crs_note" says
// "local metric frame of the field: x east, y north, metres" (RFC 7946 dropped `crs`).
// Errors: the document's decoding error (pointer into the document), or kInvalidArgument with
// pointer "" for a projection that does not parse.
ApiResult<nlohmann::json> MissionToGeoJson(const nlohmann::json& mission_document,
                                           std::string_view projection);

// An area of a map as a GeoJSON Feature: a MultiPolygon geometry and `properties`.
struct GeoJsonArea {
  MultiPolygon polygons;  // local metres
  nlohmann::json properties;
};

// Areas as a GeoJSON FeatureCollection, one Feature each, in order; positions, "projection"
// and "crs_note" as MissionToGeoJson() writes them. Errors: kInvalidArgument with pointer ""
// for a projection that does not parse or a point that does not project.
ApiResult<nlohmann::json> AreasToGeoJson(const std::vector<GeoJsonArea>& areas,
                                         std::string_view projection);

// The sampled path of a mission document as CSV: header `i,x_m,y_m,speed_mps,segment_type`,
// plus `,lon,lat` when `projection` is not "", then one row per sample of the path that
// MissionFromJson rebuilds (the document's `path`): x and y in metres to 0.1 mm, speed to
// 0.1 mm/s, segment_type the sample's segment type name, lon and lat to 1e-7 degrees. Lines end
// with "\n". Returns "" (not even the header) when the document does not decode or the
// projection does not parse; MissionToGeoJson() on the same input says why.
std::string MissionPathCsv(const nlohmann::json& mission_document, std::string_view projection);

// A mission's GeoJSON (MissionToGeoJson's text, byte for byte as json::dump writes it) or path
// CSV (MissionPathCsv's) written piece by piece, so that the text of a whole-field mission is
// never whole in memory: a piece is the collection's head, one feature or the tail, or 1024
// CSV rows. Next() appends the next piece to *out and returns kMore, kDone after the last
// piece, or kFailed when PROJ cannot transform a position (the text is then incomplete). PROJ's
// objects belong to threads, so Next() may be called from any thread (one call at a time).
class MissionTextWriter {
 public:
  virtual ~MissionTextWriter() = default;
  virtual BodyStep Next(std::string* out) = 0;
};
// Decode the document (without sampling its path for the GeoJSON) and check the projection;
// the errors are MissionToGeoJson's.
ApiResult<std::unique_ptr<MissionTextWriter>> NewMissionGeoJsonWriter(
    const nlohmann::json& mission_document, std::string_view projection);
ApiResult<std::unique_ptr<MissionTextWriter>> NewMissionPathCsvWriter(
    const nlohmann::json& mission_document, std::string_view projection);

// Decimal places of the longitudes and latitudes furrowd writes: 1e-7 degrees, about 1 cm.
inline constexpr int kLonLatDecimals = 7;

// WGS 84 (lon, lat) in degrees to the local frame of `projection`, and back. Errors:
// kInvalidArgument for a projection that does not parse or a non-finite or out-of-range input.
ApiResult<Vec2> ProjectLonLat(std::string_view projection, double lon, double lat);
ApiResult<std::pair<double, double>> UnprojectToLonLat(std::string_view projection, Vec2 local);

}  // namespace furrow::api
