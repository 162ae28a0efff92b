// libFuzzer target: bytes -> ParseJson -> the field decoders (native JSON and GeoJSON) with the
// engine's validation, as POST /v1/fields runs them. Properties: decoders never throw or report
// an undocumented error; an accepted field encodes and decodes back to the same field exactly,
// and its normalised form validates again with the same free area; a GeoJSON field's projection
// maps its local vertices back to WGS 84 and forth within 1 mm.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "api/codec.h"
#include "api/geojson.h"
#include "engine/field.h"
#include "fuzz/fuzz_check.h"

namespace furrow::fuzz {
namespace {

bool SameRing(const Ring& a, const Ring& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i] != b[i]) return false;
  }
  return true;
}

bool SameField(const Field& a, const Field& b) {
  if (a.name != b.name || !SameRing(a.boundary, b.boundary)) return false;
  if (a.obstacles.size() != b.obstacles.size()) return false;
  for (size_t i = 0; i < a.obstacles.size(); ++i) {
    if (!SameRing(a.obstacles[i], b.obstacles[i])) return false;
  }
  return true;
}

void CheckAcceptedField(const Field& field, const char* decoder) {
  const std::string text = api::FieldToJson(field).dump();
  api::ApiResult<nlohmann::json> reparsed = api::ParseJson(text);
  Check(reparsed.ok(), std::string(decoder) + ": FieldToJson output does not parse: " + text);
  api::ApiResult<Field> again = api::FieldFromJson(*reparsed);
  Check(again.ok(), std::string(decoder) + ": an accepted field is refused after a round trip: " +
                        (again.ok() ? "" : again.error().ToString()) + " in " + text);
  Check(SameField(field, *again), std::string(decoder) + ": round trip changed the field: " + text);

  StatusOr<ValidField> valid = ValidateField(field);
  Check(valid.ok(), std::string(decoder) + ": accepted field fails ValidateField");
  StatusOr<ValidField> renormalised = ValidateField(valid->field);
  Check(renormalised.ok(), std::string(decoder) + ": the normalised field fails validation: " +
                               renormalised.status().ToString() + " in " + text);
  const double a = valid->free_area_m2, b = renormalised->free_area_m2;
  Check(std::abs(a - b) <= 1e-9 * std::max(1.0, a),
        std::string(decoder) + ": normalising changed the free area: " + text);
}

void CheckProjection(const api::GeoField& geo) {
  const Vec2& local = geo.field.boundary.front();
  api::ApiResult<std::pair<double, double>> lonlat = api::UnprojectToLonLat(geo.projection, local);
  Check(lonlat.ok(), "UnprojectToLonLat fails on the field's own projection " + geo.projection);
  api::ApiResult<Vec2> back = api::ProjectLonLat(geo.projection, lonlat->first, lonlat->second);
  Check(back.ok(), "ProjectLonLat fails on the field's own projection " + geo.projection);
  Check((*back - local).norm() <= 1e-3, "projection round trip is off by more than 1 mm");
}

}  // namespace
}  // namespace furrow::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace furrow;
  using namespace furrow::fuzz;
  const std::optional<nlohmann::json> json = ParseInput(data, size);
  if (!json) return 0;
  api::ApiResult<Field> field = api::FieldFromJson(*json);
  if (field.ok()) {
    CheckAcceptedField(*field, "FieldFromJson");
  } else {
    CheckApiError(field.error(), "FieldFromJson");
  }
  api::ApiResult<api::GeoField> geo = api::FieldFromGeoJson(*json);
  if (geo.ok()) {
    CheckAcceptedField(geo->field, "FieldFromGeoJson");
    CheckProjection(*geo);
  } else {
    CheckApiError(geo.error(), "FieldFromGeoJson");
  }
  return 0;
}
