// Field files in the formats farms already have, read into one common form: polygons in WGS 84
// longitude/latitude as RFC 7946 GeoJSON Features, so that every format ends in the same checks
// (FieldFromGeoJson in geojson.h: projection, validation, pointers into the Feature).
//
// Contract: nothing here throws; fallible calls return an ApiResult whose error says what is
// wrong with the file (pointer: an RFC 6901 pointer into a JSON input, "" for binary or XML
// files, whose detail names the layer, feature or element instead).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api/codec.h"

namespace furrow::api {

// One polygon that could become a field.
struct FieldCandidate {
  std::string label;       // what ?feature= matches: the feature's name, else its index "3"
                           // ("3.1" for part 1 of a MultiPolygon feature 3)
  nlohmann::json feature;  // GeoJSON Feature, Polygon geometry in [lon, lat], properties.name
  std::string source;      // "geojson", "shapefile", "kml", "kmz", "geopackage", "isoxml"
};

// ---- GIS files through GDAL/OGR (field_files.cc) -----------------------------------------------
// Each reader returns every polygon of the file, in reading order, reprojected from the file's
// own CRS to WGS 84 lon/lat: a MultiPolygon or a KML MultiGeometry gives one candidate per
// polygon part; points, lines and features without geometry are skipped; curves are linearised.
// Rings are closed and oriented as RFC 7946 asks (outer counter-clockwise). properties.name is
// the feature's "name" attribute (any case), else "<layer> <index>"; the label is that name when
// no other candidate of the file has it, else the feature's index in the file (0-based, counting
// over the layers in order; "3.1" for part 1 of a multi-part feature 3).
// The bytes are read from memory (zips unpacked with libzip, files under GDAL's /vsimem/ with
// unique names per call, removed on return) with only the format's drivers; GDAL never touches
// the network or another file.
// Every call may run on many threads at once.
// Errors (kInvalidArgument, pointer ""): a body GDAL cannot read as the format (its reason
// quoted), a zip whose entries expand beyond kMaxImportExpandedBytes, a layer without a CRS ("the
// file's CRS is unknown: add the .prj" for a Shapefile), a CRS PROJ cannot transform, no polygon
// at all, more than kMaxImportVertices vertices over the candidates.
inline constexpr std::size_t kMaxImportExpandedBytes = 32u << 20;
inline constexpr std::size_t kMaxImportVertices = 10 * 20000;  // ten fields at FieldLimits' max

// application/zip: a zipped Shapefile (every .shp in the zip, with its .shx, .dbf and .prj) or a
// zipped ISOXML TASKDATA directory (an entry named TASKDATA.XML in any folder, in any case).
ApiResult<std::vector<FieldCandidate>> CandidatesFromZip(std::string_view bytes);
ApiResult<std::vector<FieldCandidate>> CandidatesFromShapefileZip(std::string_view bytes);
ApiResult<std::vector<FieldCandidate>> CandidatesFromKml(std::string_view bytes);
// A KMZ: a zip holding doc.kml (else the first .kml entry).
ApiResult<std::vector<FieldCandidate>> CandidatesFromKmz(std::string_view bytes);
ApiResult<std::vector<FieldCandidate>> CandidatesFromGeoPackage(std::string_view bytes);

// ---- ISOXML partfields (isoxml_import.cc) ------------------------------------------------------
// ISO 11783-10 TASKDATA.XML (root ISO11783_TaskData, versions 3 and 4): one candidate per
// partfield PFD and boundary polygon PLN of type A="1" in it (label: the designator C when
// unique, else the PFD id A; "PFD1.1" when a partfield has two boundary polygons). The boundary's
// exterior LSG A="1" is the outer ring, its interior LSGs A="2" holes; polygons of type 6
// (obstacle), 3 (water surface) and 4 (building) in the partfield become holes of the boundary
// that holds their first point. Points are PNT C (north, latitude) and D (east, longitude).
// Errors (kInvalidArgument, pointer "", the detail names the element): not well-formed XML, no
// ISO11783_TaskData root, no PFD, a partfield without a boundary polygon, a polygon without an
// exterior ring, a line string without points, a point without numeric C and D, a reference
// (TSK E, C, D; PFD E, F) to an element the file does not define, an external file reference
// (XFR) that a lone TASKDATA.XML cannot resolve.
ApiResult<std::vector<FieldCandidate>> CandidatesFromIsoxml(std::string_view xml);
// A zipped TASKDATA directory: its TASKDATA.XML, with external files (XFR) read from beside it.
ApiResult<std::vector<FieldCandidate>> CandidatesFromIsoxmlZip(std::string_view bytes);

// ---- choosing one candidate (a minimal version, to be folded into the GeoJSON helper's) --------
// The candidate labelled `choice`, or the only one when there is no choice. Errors
// (kInvalidArgument, pointer ""): no candidate, several and no choice, or no candidate with that
// label; the detail lists the labels.
ApiResult<FieldCandidate> ChooseFieldCandidate(std::vector<FieldCandidate> candidates,
                                               const std::optional<std::string>& choice);

}  // namespace furrow::api
