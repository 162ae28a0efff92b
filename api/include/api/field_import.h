// Field files in the formats farms already have, read into one common form: polygons in WGS 84
// longitude/latitude as RFC 7946 GeoJSON Features, so that every format ends in the same checks
// (FieldFromGeoJson in geojson.h: projection, validation, pointers into the Feature).
//
// A reader turns a request body into candidates, one per polygon that could become a field;
// ChooseCandidate() then picks the one a request asks for (POST /v1/fields?feature=...), or the
// caller takes them all (?all=true), and CandidateField() checks and projects it.
//
// Contract: nothing here throws; fallible calls return an ApiResult whose error says what is
// wrong with the file (pointer: an RFC 6901 pointer into a JSON input, "" for binary or XML
// files, whose detail names the layer, feature or element instead).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api/codec.h"
#include "api/geojson.h"

namespace furrow::api {

// One polygon that could become a field.
struct FieldCandidate {
  std::string label;       // what ?feature= matches: the feature's name, else its index "3"
                           // ("3.1" for part 1 of a MultiPolygon feature 3)
  nlohmann::json feature;  // GeoJSON Feature, Polygon geometry in [lon, lat], properties.name
  std::string source;      // "geojson", "shapefile", "kml", "kmz", "geopackage", "isoxml"
  // JSON inputs only: the Feature's RFC 6901 pointer in the input ("/features/3", "" for a lone
  // Feature), so that errors point into the input. Unset for other formats: their errors get
  // pointer "" and a detail starting with the label.
  std::optional<std::string> pointer = std::nullopt;
  int part = -1;           // a MultiPolygon part's index: its rings are at .../coordinates/<part>
  std::string index = "";  // the position, "3" or "3.1", which ?feature= matches too; "" if none
};

// What a reader found in one body.
struct FieldCandidates {
  std::vector<FieldCandidate> candidates;  // in document order
  std::size_t feature_count = 0;           // features read, candidates or not
  std::map<std::string, int> skipped;      // features that are no polygon, by geometry type
  std::string container = "file";          // how messages name the body: "collection", ...
  // Set instead of candidates when a JSON body is Furrow's native field JSON (no `type`).
  std::optional<nlohmann::json> native;
};

// A Feature or a FeatureCollection (RFC 7946); any other JSON without `type` is native field
// JSON (FieldCandidates::native). Each Polygon feature is one candidate, as given. A
// MultiPolygon feature with one polygon is one candidate too, its geometry rewritten as that
// Polygon (many tools write every polygon layer as MultiPolygon); with several polygons each is a
// candidate "N.K" (or "<name>.K", also properties.name of its Feature), a separate field. Features
// of other geometry types (or none) are skipped and counted. The label is properties.name when it
// is a non-empty string, else the index. Errors (kInvalidArgument): `type` neither "Feature" nor
// "FeatureCollection" (/type), `features` not an array (/features), a feature not an object or
// not of type "Feature" (/features/N, /features/N/type), without `geometry` or with a geometry
// whose `type` is not a string (/features/N/geometry...), a MultiPolygon whose coordinates are
// not an array (.../geometry/coordinates). A lone Feature that is no (Multi)Polygon is refused
// with FieldFromGeoJson's error.
ApiResult<FieldCandidates> GeoJsonCandidates(const nlohmann::json& document);

// Picks the candidate `choice` names (the ?feature= query parameter), kInvalidArgument with
// pointer "" otherwise:
//  - no choice: the only candidate; none is an error saying what the body held instead ("no
//    Polygon feature in the collection (3 features: 2 Point, 1 LineString)"), several an error
//    listing them and how to choose (?feature=, ?all=true);
//  - a choice: the candidate whose label is the choice, else the one whose index is (a name is
//    matched first, so a feature named "2" wins over index 2); a name two candidates share is
//    an error listing their indices; a choice that matches nothing an error listing the labels.
// Lists stop after kMaxListedCandidates, saying how many more there are.
inline constexpr std::size_t kMaxListedCandidates = 20;
ApiResult<FieldCandidate> ChooseCandidate(const FieldCandidates& found,
                                          const std::optional<std::string>& choice);
// The 0-candidate error of ChooseCandidate(), for callers that take every candidate.
ApiError NoCandidateError(const FieldCandidates& found);

// FieldFromGeoJson() on the candidate's feature, with errors relocated into the input: a JSON
// input's pointer gets the feature's pointer in front (and a part's index after
// /geometry/coordinates); other formats get pointer "" and "<label>: " before the detail.
ApiResult<GeoField> CandidateField(const FieldCandidate& candidate, const FieldLimits& limits = {});

// The formats POST /v1/fields reads, by media type (Content-Type without parameters): one row
// per format, each a reader from the body's bytes. The JSON readers fail with ParseJson()'s
// errors (IsJsonSyntaxError() tells a syntax error, a 400, from a bad value).
using FieldReader = ApiResult<FieldCandidates> (*)(std::string_view body);
struct FieldFormat {
  std::string_view media_type;
  FieldReader read;
};
const std::vector<FieldFormat>& FieldFormats();
// The row for `media_type` (lower-case, without parameters), nullptr when none reads it.
const FieldFormat* FindFieldFormat(std::string_view media_type);

}  // namespace furrow::api
