// libFuzzer target: bytes -> ParseJson -> the planning request's parameters (POST /v1/missions:
// the body less field_id, PlanParamsFromJson) and the mission document codec (MissionFromJson,
// which furrowd runs on a stored mission before dispatching it to furrow-agent, GET
// /v1/missions/{id}.geojson and .csv). Properties: no decoder throws or reports an undocumented
// error; accepted parameters pass the planner's own check and survive an encode/decode round
// trip; an accepted mission document re-encodes to a document that decodes to the same mission,
// and its GeoJSON and CSV renderings succeed.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "api/codec.h"
#include "api/geojson.h"
#include "api/isoxml_export.h"
#include "engine/planner.h"
#include "fuzz/fuzz_check.h"

namespace furrow::fuzz {
namespace {

// A valid UTM projection string (geojson.h), to render the documents in WGS 84 as well.
constexpr std::string_view kProjection = "EPSG:32632 +e0=649187 +n0=5318235";

void CheckPlanParams(const nlohmann::json& request) {
  nlohmann::json body = request;
  if (body.is_object()) body.erase("field_id");  // as the missions handler does
  api::ApiResult<PlanParams> params = api::PlanParamsFromJson(body);
  if (!params.ok()) {
    CheckApiError(params.error(), "PlanParamsFromJson");
    return;
  }
  const Status valid = ValidatePlanParams(*params);
  Check(valid.ok(),
        "decoded parameters fail ValidatePlanParams: " + valid.ToString() + " in " + body.dump());
  const nlohmann::json encoded = api::PlanParamsToJson(*params);
  api::ApiResult<PlanParams> again = api::PlanParamsFromJson(encoded);
  Check(again.ok(), "PlanParamsToJson output is refused: " +
                        (again.ok() ? "" : again.error().ToString()) + " in " + encoded.dump());
  Check(api::PlanParamsToJson(*again) == encoded,
        "plan parameters round trip differs: " + encoded.dump());
}

void CheckMissionDocument(const nlohmann::json& document) {
  api::ApiResult<Mission> mission = api::MissionFromJson(document);
  if (!mission.ok()) {
    CheckApiError(mission.error(), "MissionFromJson");
    return;
  }
  const nlohmann::json encoded = api::MissionToJson(*mission);
  api::ApiResult<Mission> again = api::MissionFromJson(encoded);
  Check(again.ok(),
        "MissionToJson output is refused: " + (again.ok() ? "" : again.error().ToString()));
  Check(api::MissionToJson(*again) == encoded, "mission round trip differs");

  // MissionToGeoJson also decodes the optional embedded `field`, which MissionFromJson ignores.
  const auto field = document.find("field");
  if (field != document.end() && !api::FieldFromJsonUnchecked(*field).ok()) return;
  api::ApiResult<nlohmann::json> local = api::MissionToGeoJson(document, "");
  Check(local.ok(), "MissionToGeoJson fails on a document MissionFromJson accepts: " +
                        (local.ok() ? "" : local.error().ToString()));
  std::size_t covered = 0;
  for (const nlohmann::json& feature : (*local)["features"]) {
    const nlohmann::json& properties = feature["properties"];
    if (properties["layer"] == "segment") covered += properties["segments"].get<std::size_t>();
  }
  Check(covered == mission->segments.size(), "MissionToGeoJson's runs miss segments");
  Check(!api::MissionPathCsv(document, "").empty(), "MissionPathCsv is empty on a valid document");
  // Far-away local coordinates may fall outside the UTM region: an error is fine, a crash not.
  if (api::ApiResult<nlohmann::json> wgs84 = api::MissionToGeoJson(document, kProjection);
      !wgs84.ok()) {
    CheckApiError(wgs84.error(), "MissionToGeoJson");
  }
  (void)api::MissionPathCsv(document, kProjection);
  if (api::ApiResult<std::string> taskdata = api::MissionTaskDataXml(document, kProjection);
      !taskdata.ok()) {
    CheckApiError(taskdata.error(), "MissionTaskDataXml");
  }
}

}  // namespace
}  // namespace furrow::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace furrow;
  using namespace furrow::fuzz;
  const std::optional<nlohmann::json> json = ParseInput(data, size);
  if (!json) return 0;
  CheckPlanParams(*json);
  CheckMissionDocument(*json);
  return 0;
}
