// Field candidates: the GeoJSON reader, the choice among candidates, and the table of the formats
// POST /v1/fields reads (contract in field_import.h).
#include "api/field_import.h"

#include <algorithm>
#include <utility>

namespace furrow::api {
namespace {

using json = nlohmann::json;

constexpr char kCoordinates[] = "/geometry/coordinates";

ApiError Invalid(std::string pointer, std::string detail) {
  return ApiError{StatusCode::kInvalidArgument, std::move(pointer), std::move(detail)};
}

std::string TypeName(const json& j) {
  return j.is_string() ? j.dump(-1, ' ', false, json::error_handler_t::replace)
                       : std::string(j.type_name());
}

// properties.name when it is a non-empty string; "" otherwise (FieldFromGeoJson judges it).
std::string FeatureName(const json& feature) {
  auto properties = feature.find("properties");
  if (properties == feature.end() || !properties->is_object()) return "";
  auto name = properties->find("name");
  return name != properties->end() && name->is_string() ? name->get<std::string>() : "";
}

std::string Plural(std::size_t count, const std::string& noun) {
  return std::to_string(count) + " " + noun + (count == 1 ? "" : "s");
}

// Reads one feature (at `pointer`, index `index` in its collection) into *found.
std::optional<ApiError> ReadFeature(const json& feature, const std::string& pointer,
                                    std::size_t index, FieldCandidates* found) {
  if (!feature.is_object()) {
    return Invalid(pointer, "a feature must be a JSON object, not " + TypeName(feature));
  }
  auto type = feature.find("type");
  if (type == feature.end()) return Invalid(pointer + "/type", "missing required member");
  if (*type != "Feature") {
    return Invalid(pointer + "/type", "must be \"Feature\", not " + TypeName(*type));
  }
  ++found->feature_count;
  auto geometry = feature.find("geometry");
  if (geometry == feature.end()) return Invalid(pointer + "/geometry", "missing required member");
  if (geometry->is_null()) {
    ++found->skipped["no geometry"];
    return std::nullopt;
  }
  if (!geometry->is_object()) {
    return Invalid(pointer + "/geometry",
                   "must be a geometry object or null, not " + TypeName(*geometry));
  }
  auto geometry_type = geometry->find("type");
  if (geometry_type == geometry->end() || !geometry_type->is_string()) {
    return Invalid(pointer + "/geometry/type", geometry_type == geometry->end()
                                                   ? "missing required member"
                                                   : "must be a string");
  }
  const std::string name = FeatureName(feature);
  const std::string number = std::to_string(index);
  if (*geometry_type == "Polygon") {
    found->candidates.push_back(
        {name.empty() ? number : name, feature, "geojson", pointer, -1, number});
    return std::nullopt;
  }
  if (*geometry_type != "MultiPolygon") {
    ++found->skipped[geometry_type->get<std::string>()];
    return std::nullopt;
  }
  auto coordinates = geometry->find("coordinates");
  if (coordinates == geometry->end() || !coordinates->is_array()) {
    return Invalid(pointer + kCoordinates,
                   coordinates == geometry->end()
                       ? std::string("missing required member")
                       : "must be an array of polygons, not " + TypeName(*coordinates));
  }
  if (coordinates->empty()) {
    ++found->skipped["empty MultiPolygon"];
    return std::nullopt;
  }
  const bool one_part = coordinates->size() == 1;
  for (std::size_t k = 0; k < coordinates->size(); ++k) {
    FieldCandidate candidate;
    candidate.index = one_part ? number : number + "." + std::to_string(k);
    candidate.label =
        name.empty() ? candidate.index : (one_part ? name : name + "." + std::to_string(k));
    candidate.feature = feature;
    candidate.feature["geometry"] = {{"type", "Polygon"}, {"coordinates", (*coordinates)[k]}};
    if (!name.empty()) candidate.feature["properties"]["name"] = candidate.label;
    candidate.source = "geojson";
    candidate.pointer = pointer;
    candidate.part = static_cast<int>(k);
    found->candidates.push_back(std::move(candidate));
  }
  return std::nullopt;
}

// A lone Feature: a collection of one, except that its pointers have no /features/0 and one
// that is no polygon is refused as FieldFromGeoJson refuses it.
ApiResult<FieldCandidates> LoneFeatureCandidates(const json& feature) {
  FieldCandidates found;
  found.container = "feature";
  auto geometry = feature.find("geometry");
  const bool polygonal = geometry != feature.end() && geometry->is_object() &&
                         (geometry->value("type", json()) == "Polygon" ||
                          geometry->value("type", json()) == "MultiPolygon");
  if (!polygonal) {
    ApiResult<GeoField> refused = FieldFromGeoJson(feature);
    if (!refused.ok()) return refused.error();
  }
  if (std::optional<ApiError> e = ReadFeature(feature, "", 0, &found)) return *e;
  return found;
}

ApiResult<FieldCandidates> ReadGeoJsonBody(std::string_view body) {
  ApiResult<json> document = ParseJson(body);
  if (!document.ok()) return document.error();
  return GeoJsonCandidates(*document);
}

// `"North" (0)` for a named candidate, `2` for one known by its index alone.
std::string Describe(const FieldCandidate& candidate) {
  if (candidate.label == candidate.index) return candidate.index;
  const std::string quoted =
      json(candidate.label).dump(-1, ' ', false, json::error_handler_t::replace);
  return candidate.index.empty() ? quoted : quoted + " (" + candidate.index + ")";
}

std::string DescribeList(const std::vector<const FieldCandidate*>& candidates) {
  std::string list;
  for (std::size_t i = 0; i < candidates.size() && i < kMaxListedCandidates; ++i) {
    list += (i == 0 ? "" : ", ") + Describe(*candidates[i]);
  }
  if (candidates.size() > kMaxListedCandidates) {
    list += " and " + std::to_string(candidates.size() - kMaxListedCandidates) + " more";
  }
  return list;
}

std::vector<const FieldCandidate*> All(const FieldCandidates& found) {
  std::vector<const FieldCandidate*> all;
  for (const FieldCandidate& candidate : found.candidates) all.push_back(&candidate);
  return all;
}

constexpr char kHowToChoose[] =
    "; choose one with ?feature=<name or index>, or create one field per polygon with ?all=true";

}  // namespace

ApiResult<FieldCandidates> GeoJsonCandidates(const json& document) {
  if (!document.is_object() || !document.contains("type")) {
    FieldCandidates native;
    native.native = document;
    return native;
  }
  const json& type = document["type"];
  if (type == "Feature") return LoneFeatureCandidates(document);
  if (type != "FeatureCollection") {
    std::string detail = "must be \"Feature\" or \"FeatureCollection\", not " + TypeName(type);
    if (type == "Polygon" || type == "MultiPolygon") detail += " (wrap the geometry in a Feature)";
    return Invalid("/type", detail);
  }
  auto features = document.find("features");
  if (features == document.end()) return Invalid("/features", "missing required member");
  if (!features->is_array()) {
    return Invalid("/features", "must be an array of Features, not " + TypeName(*features));
  }
  FieldCandidates found;
  found.container = "collection";
  for (std::size_t i = 0; i < features->size(); ++i) {
    if (std::optional<ApiError> e =
            ReadFeature((*features)[i], "/features/" + std::to_string(i), i, &found)) {
      return *e;
    }
  }
  return found;
}

ApiError NoCandidateError(const FieldCandidates& found) {
  std::vector<std::pair<std::string, int>> skipped(found.skipped.begin(), found.skipped.end());
  std::stable_sort(skipped.begin(), skipped.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  std::string detail = "no Polygon feature in the " + found.container + " (" +
                       Plural(found.feature_count, "feature");
  for (std::size_t i = 0; i < skipped.size(); ++i) {
    detail += (i == 0 ? ": " : ", ") + std::to_string(skipped[i].second) + " " + skipped[i].first;
  }
  return Invalid("", detail + ")");
}

ApiResult<FieldCandidate> ChooseCandidate(const FieldCandidates& found,
                                          const std::optional<std::string>& choice) {
  if (found.candidates.empty()) return NoCandidateError(found);
  if (!choice) {
    if (found.candidates.size() == 1) return found.candidates.front();
    return Invalid("", "the " + found.container + " has " +
                           Plural(found.candidates.size(), "polygon") + ": " +
                           DescribeList(All(found)) + kHowToChoose);
  }
  std::vector<const FieldCandidate*> named;
  for (const FieldCandidate& candidate : found.candidates) {
    // An unnamed candidate's label is its index, matched below.
    const bool is_name = candidate.label != candidate.index;
    if (is_name && candidate.label == *choice) named.push_back(&candidate);
  }
  if (named.size() == 1) return *named.front();
  const std::string quoted = json(*choice).dump(-1, ' ', false, json::error_handler_t::replace);
  if (named.size() > 1) {
    std::string indices;
    for (const FieldCandidate* candidate : named) {
      indices += (indices.empty() ? "?feature=" : " or ?feature=") + candidate->index;
    }
    return Invalid("", Plural(named.size(), "polygon") + " are named " + quoted +
                           ": choose by index, " + indices);
  }
  for (const FieldCandidate& candidate : found.candidates) {
    if (!candidate.index.empty() && candidate.index == *choice) return candidate;
  }
  return Invalid("", "?feature=" + quoted + " matches no polygon of the " + found.container +
                         "; it has " + DescribeList(All(found)));
}

ApiResult<GeoField> CandidateField(const FieldCandidate& candidate, const FieldLimits& limits) {
  ApiResult<GeoField> field = FieldFromGeoJson(candidate.feature, limits);
  if (field.ok()) return field;
  ApiError error = field.error();
  if (!candidate.pointer) {
    const std::string where = error.pointer.empty() ? "" : " (at " + error.pointer + ")";
    return ApiError{error.code, "", candidate.label + ": " + error.detail + where};
  }
  const std::string coordinates = kCoordinates;
  if (candidate.part >= 0 && error.pointer.rfind(coordinates, 0) == 0) {
    error.pointer = coordinates + "/" + std::to_string(candidate.part) +
                    error.pointer.substr(coordinates.size());
  }
  error.pointer = *candidate.pointer + error.pointer;
  return error;
}

const std::vector<FieldFormat>& FieldFormats() {
  static const std::vector<FieldFormat> formats = {
      {"application/json", ReadGeoJsonBody, true},
      {"application/geo+json", ReadGeoJsonBody, true},
      {"application/zip", CandidatesFromZip},  // a Shapefile or a TASKDATA directory
      {"application/vnd.google-earth.kml+xml", CandidatesFromKml},
      {"application/vnd.google-earth.kmz", CandidatesFromKmz},
      {"application/geopackage+sqlite3", CandidatesFromGeoPackage},
      {"application/xml", CandidatesFromIsoxml},  // ISOXML TASKDATA.XML
      {"text/xml", CandidatesFromIsoxml},
  };
  return formats;
}

const FieldFormat* FindFieldFormat(std::string_view media_type) {
  for (const FieldFormat& format : FieldFormats()) {
    if (format.media_type == media_type) return &format;
  }
  return nullptr;
}

}  // namespace furrow::api
