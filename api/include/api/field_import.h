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

// ---- GIS files through GDAL/OGR (field_files.cc) -----------------------------------------------
// Each reader returns every polygon of the file, in reading order (container "file", feature_count
// and skipped as GeoJsonCandidates() counts them), reprojected from the file's own CRS to WGS 84
// lon/lat: a MultiPolygon or a KML MultiGeometry gives one candidate per polygon ("N.K"); curves
// are linearised. Rings are closed and oriented as RFC 7946 asks (outer counter-clockwise). The
// index is the feature's position in the file (0-based, counting over the layers in order); the
// label and properties.name its "name" attribute (any case) when it has one ("<name>.K" for a
// part), else the index.
// The bytes stay in memory (zips unpacked with libzip, files under GDAL's /vsimem/ with unique
// names per call, removed on return) and are opened with the format's drivers only; GDAL never
// touches the network or another file. Every call may run on many threads at once.
// Errors (kInvalidArgument, pointer ""): a body GDAL cannot read as the format (its reason
// quoted), a zip that cannot be unpacked or whose files expand beyond kMaxImportExpandedBytes, a
// layer without a CRS ("the file's CRS is unknown: add the .prj" for a Shapefile without one), a
// CRS PROJ cannot transform, more than kMaxImportVertices vertices over the candidates.
inline constexpr std::size_t kMaxImportExpandedBytes = 32u << 20;
inline constexpr std::size_t kMaxImportVertices = 10 * 20000;  // ten fields at FieldLimits' max

// application/zip: a zipped Shapefile (every .shp in the zip, with its .shx, .dbf and .prj) or a
// zipped ISOXML TASKDATA directory (an entry named TASKDATA.XML in any folder, in any case).
ApiResult<FieldCandidates> CandidatesFromZip(std::string_view bytes);
ApiResult<FieldCandidates> CandidatesFromShapefileZip(std::string_view bytes);
ApiResult<FieldCandidates> CandidatesFromKml(std::string_view bytes);
// A KMZ: a zip holding doc.kml (else the first .kml entry).
ApiResult<FieldCandidates> CandidatesFromKmz(std::string_view bytes);
ApiResult<FieldCandidates> CandidatesFromGeoPackage(std::string_view bytes);

// ---- ISOXML partfields (isoxml_import.cc) ------------------------------------------------------
// ISO 11783-10 TASKDATA.XML (root ISO11783_TaskData, versions 3 and 4): one candidate per
// partfield PFD (index: its id A; label and name: its designator C, else the id) and boundary
// polygon PLN of type A="1" in it ("PFD1.1" for the second of a partfield with two). The
// boundary's exterior LSG A="1" is the outer ring, its interior LSGs A="2" holes; polygons of
// type 6 (obstacle), 3 (water surface) and 4 (building) in the partfield become holes of the
// boundary that holds their first point. Points are PNT C (north, latitude) and D (east,
// longitude). Errors (kInvalidArgument, pointer "", the detail names the element): not
// well-formed XML, no ISO11783_TaskData root, no PFD, a PFD without id, a partfield without a
// boundary polygon, a polygon without exactly one exterior ring, a line string without points, a
// point without numeric C and D, a reference (TSK C, D, E; PFD E, F, I) to an element the file
// does not define, an external file reference (XFR) that a lone TASKDATA.XML cannot resolve.
ApiResult<FieldCandidates> CandidatesFromIsoxml(std::string_view xml);
// A zipped TASKDATA directory: its TASKDATA.XML, with external files (XFR) read from beside it.
ApiResult<FieldCandidates> CandidatesFromIsoxmlZip(std::string_view bytes);

// The formats POST /v1/fields reads, by media type (Content-Type without parameters): one row
// per format, each a reader from the body's bytes. The JSON readers fail with ParseJson()'s
// errors (IsJsonSyntaxError() tells a syntax error, a 400, from a bad value); a field file that
// does not read is a 422 whatever its error (its detail says what is wrong with the file).
using FieldReader = ApiResult<FieldCandidates> (*)(std::string_view body);
struct FieldFormat {
  std::string_view media_type;
  FieldReader read;
  bool json = false;  // whether the body is JSON text (ParseJson()'s errors)
};
const std::vector<FieldFormat>& FieldFormats();
// The row for `media_type` (lower-case, without parameters), nullptr when none reads it.
const FieldFormat* FindFieldFormat(std::string_view media_type);

}  // namespace furrow::api
