// Field files in the formats farms already have, read into one common form: polygons in WGS 84
// longitude/latitude as RFC 7946 GeoJSON Features, so that every format ends in the same checks
// (FieldFromGeoJson in geojson.h: projection, validation, pointers into the Feature).
//
// Contract: nothing here throws; fallible calls return an ApiResult whose error says what is
// wrong with the file (pointer: an RFC 6901 pointer into a JSON input, "" for binary or XML
// files, whose detail names the layer, feature or element instead).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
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

}  // namespace furrow::api
