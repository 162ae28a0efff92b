// The OpenAPI 3.0 document, built from the route table so that it cannot drift from the routes
// actually served; the schemas below describe the bodies.
#include <nlohmann/json.hpp>

#include "engine/robot.h"
#include "routes.h"

namespace furrow::api {
namespace {

using nlohmann::json;

constexpr const char* kSchemas = R"json({
  "Problem": {"type": "object", "description": "RFC 9457 problem details",
    "properties": {"type": {"type": "string"}, "title": {"type": "string"},
      "status": {"type": "integer"}, "detail": {"type": "string"}, "instance": {"type": "string"},
      "pointer": {"type": "string", "description": "RFC 6901 pointer to the bad member"}}},
  "Health": {"type": "object", "properties": {"status": {"type": "string", "enum": ["ok"]}}},
  "Point": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2,
    "description": "[x, y] in metres, local frame (X east, Y north)"},
  "Ring": {"type": "array", "items": {"$ref": "#/components/schemas/Point"}, "minItems": 3},
  "NativeField": {"type": "object", "required": ["boundary"], "additionalProperties": false,
    "properties": {"name": {"type": "string", "maxLength": 200},
      "boundary": {"$ref": "#/components/schemas/Ring"},
      "obstacles": {"type": "array", "items": {"$ref": "#/components/schemas/Ring"}}}},
  "GeoJsonFieldFeature": {"type": "object", "required": ["type", "geometry"],
    "description": "RFC 7946 Feature with a WGS84 Polygon: first ring the boundary, further rings obstacles",
    "properties": {"type": {"type": "string", "enum": ["Feature"]},
      "properties": {"type": "object", "properties": {"name": {"type": "string"}}},
      "geometry": {"type": "object", "properties": {"type": {"type": "string", "enum": ["Polygon"]},
        "coordinates": {"type": "array", "items": {"type": "array",
          "items": {"type": "array", "items": {"type": "number"}}}}}}}},
  "FieldInput": {"oneOf": [{"$ref": "#/components/schemas/NativeField"},
    {"$ref": "#/components/schemas/GeoJsonFieldFeature"}]},
  "Field": {"type": "object", "properties": {"id": {"type": "integer"}, "name": {"type": "string"},
    "created_at": {"type": "string", "format": "date-time"},
    "source": {"type": "string", "enum": ["native", "geojson"]},
    "field": {"$ref": "#/components/schemas/NativeField"},
    "area_m2": {"type": "number", "description": "free area (boundary minus obstacles), m^2"},
    "geojson": {"$ref": "#/components/schemas/GeoJsonFieldFeature"},
    "projection": {"type": "string", "description": "how local metres map to WGS84"},
    "warnings": {"type": "array", "description": "GeoJSON fields: what to check although the field was accepted (a clockwise boundary: lat/lon swapped?)",
      "items": {"type": "object", "properties": {"pointer": {"type": "string"}, "detail": {"type": "string"}}}}}},
  "FieldList": {"type": "object", "properties": {
    "fields": {"type": "array", "items": {"$ref": "#/components/schemas/Field"}},
    "next_page_token": {"type": "string", "nullable": true}}},
  "MissionRequest": {"type": "object", "required": ["field_id"],
    "description": "field_id plus the plan parameters; all but field_id optional",
    "properties": {"field_id": {"type": "integer", "minimum": 1},
      "swath_width_m": {"type": "number", "exclusiveMinimum": 0, "default": 0.3},
      "sweep_angle_deg": {"oneOf": [{"type": "number"}, {"type": "string", "enum": ["auto"]}]},
      "order": {"type": "string", "enum": ["paper", "ga"], "default": "ga"},
      "seed": {"type": "integer", "minimum": 0, "default": 1},
      "robot": {"type": "object", "properties": {"width_m": {"type": "number"},
        "length_m": {"type": "number"}, "wheelbase_m": {"type": "number"},
        "max_speed_mps": {"type": "number"}, "max_angular_speed_radps": {"type": "number"},
        "min_turn_radius_m": {"type": "number"}, "cruise_speed_mps": {"type": "number"},
        "max_accel_mps2": {"type": "number"}}},
      "cruise_speed_mps": {"type": "number", "exclusiveMinimum": 0},
      "robot_width_m": {"type": "number", "exclusiveMinimum": 0},
      "min_turn_radius_m": {"type": "number", "exclusiveMinimum": 0},
      "headlands": {"type": "boolean", "default": true},
      "sample_step_m": {"type": "number", "minimum": 0.001, "maximum": 0.1},
      "ga_population": {"type": "integer", "minimum": 1, "maximum": 10000},
      "ga_generations": {"type": "integer", "minimum": 1, "maximum": 100000},
      "measure_coverage": {"type": "boolean", "default": true}}},
  "MissionSummary": {"type": "object", "properties": {"id": {"type": "integer"},
    "field_id": {"type": "integer"},
    "status": {"type": "string", "enum": ["planned", "dispatched", "accepted", "running",
      "completed", "aborted", "cancelled"]},
    "robot_id": {"type": "string", "nullable": true},
    "created_at": {"type": "string", "format": "date-time"},
    "updated_at": {"type": "string", "format": "date-time"}}},
  "Mission": {"allOf": [{"$ref": "#/components/schemas/MissionSummary"}, {"type": "object",
    "description": "the planner's mission document",
    "properties": {"field_name": {"type": "string"}, "params": {"type": "object"},
      "segments": {"type": "array", "items": {"type": "object"}},
      "path": {"type": "array", "items": {"$ref": "#/components/schemas/Point"}},
      "speeds_mps": {"type": "array", "items": {"type": "number"}},
      "stats": {"type": "object"}, "cells": {"type": "array", "items": {"type": "object"}},
      "order": {"type": "array", "items": {"type": "integer"}},
      "field": {"$ref": "#/components/schemas/NativeField"}}}]},
  "MissionList": {"type": "object", "properties": {
    "missions": {"type": "array", "items": {"$ref": "#/components/schemas/MissionSummary"}},
    "next_page_token": {"type": "string", "nullable": true}}},
  "TelemetrySample": {"type": "object", "properties": {"seq": {"type": "integer"},
    "t_s": {"type": "number"}, "x_m": {"type": "number"}, "y_m": {"type": "number"},
    "heading_rad": {"type": "number"}, "speed_mps": {"type": "number"},
    "lateral_error_m": {"type": "number"}, "heading_error_rad": {"type": "number"},
    "segment": {"type": "integer"},
    "path_s_m": {"type": "number", "nullable": true, "description": "arc length along the mission path of the robot tracker's reference (m); null in samples stored before robots reported it"}}},
  "Telemetry": {"type": "object", "properties": {"mission_id": {"type": "integer"},
    "samples": {"type": "array", "items": {"$ref": "#/components/schemas/TelemetrySample"}},
    "next_after_seq": {"type": "integer", "nullable": true}}},
  "Report": {"type": "object", "properties": {"mission_id": {"type": "integer"},
    "status": {"type": "string"}, "sample_count": {"type": "integer"},
    "path_position_count": {"type": "integer", "description": "samples with path_s_m, each measured at that arc length; the others are searched from the previous sample"},
    "seq": {"type": "object", "properties": {"min": {"type": "integer"},
      "max": {"type": "integer"}, "contiguous": {"type": "integer"},
      "missing": {"type": "integer"}}},
    "metrics": {"type": "object", "description": "planned and tracked length (m), run time (s), lateral (m) and heading (rad) error statistics overall, on straights and on turns"}}},
  "DispatchRequest": {"type": "object", "required": ["robot_id"], "additionalProperties": false,
    "properties": {"robot_id": {"type": "string", "minLength": 1}}},
  "Robot": {"type": "object", "properties": {"id": {"type": "string"},
    "status": {"type": "string", "enum": ["online", "busy", "offline"]},
    "last_seen": {"type": "string", "format": "date-time", "nullable": true},
    "mission_id": {"type": "integer", "nullable": true},
    "mode": {"type": "string", "description": "the robot's own report: idle, accepted, running, paused, completed, aborted, cancelled"},
    "progress": {"type": "number", "minimum": 0, "maximum": 1},
    "pose": {"type": "object", "properties": {"x_m": {"type": "number"},
      "y_m": {"type": "number"}, "heading_rad": {"type": "number"}}},
    "speed_mps": {"type": "number"}}},
  "RobotList": {"type": "object", "properties": {
    "robots": {"type": "array", "items": {"$ref": "#/components/schemas/Robot"}}}},
  "TokenRequest": {"type": "object", "required": ["role"], "additionalProperties": false,
    "properties": {"role": {"type": "string", "enum": ["viewer", "operator", "admin"]},
      "name": {"type": "string", "maxLength": 200}}},
  "Token": {"type": "object", "properties": {"id": {"type": "integer"},
    "name": {"type": "string"}, "role": {"type": "string"},
    "created_at": {"type": "string", "format": "date-time"}}},
  "CreatedToken": {"allOf": [{"$ref": "#/components/schemas/Token"}, {"type": "object",
    "properties": {"token": {"type": "string", "description": "the secret, shown once"}}}]},
  "TokenList": {"type": "object", "properties": {
    "tokens": {"type": "array", "items": {"$ref": "#/components/schemas/Token"}}}}
})json";

json Ref(const std::string& schema) {
  return {{"$ref", "#/components/schemas/" + schema}};
}

json Operation(const Route& route) {
  json operation = {{"summary", route.summary}, {"operationId", route.method + " " + route.path}};
  if (!route.role) {
    operation["security"] = json::array();
  } else {
    operation["x-furrow-role"] = storage::RoleName(*route.role);
  }
  json parameters = json::array();
  if (route.path.find("{id}") != std::string::npos) {
    const bool text_id = route.path.rfind("/v1/robots/", 0) == 0;  // robot ids are names
    parameters.push_back({{"name", "id"},
                          {"in", "path"},
                          {"required", true},
                          {"schema", {{"type", text_id ? "string" : "integer"}}}});
  }
  for (const std::string& name : route.query_params) {
    const bool is_text = name == "status" || name == "page_token" || name == "downsample";
    parameters.push_back({{"name", name},
                          {"in", "query"},
                          {"required", false},
                          {"schema", {{"type", is_text ? "string" : "integer"}}}});
  }
  if (route.method == "POST") {
    parameters.push_back({{"name", "Idempotency-Key"},
                          {"in", "header"},
                          {"required", false},
                          {"schema", {{"type", "string"}, {"maxLength", 200}}}});
  }
  if (!parameters.empty()) operation["parameters"] = parameters;
  if (!route.request_schema.empty()) {
    json content = {{"application/json", {{"schema", Ref(route.request_schema)}}}};
    if (route.request_schema == "FieldInput") {
      content["application/geo+json"] = {{"schema", Ref("GeoJsonFieldFeature")}};
    }
    operation["requestBody"] = {{"required", true}, {"content", content}};
  }
  json responses = json::object();
  for (int status : route.statuses) {
    json response = {{"description", ReasonPhrase(status)}};
    if (status >= 400) {
      response["content"] = {{"application/problem+json", {{"schema", Ref("Problem")}}}};
    } else if (status / 100 == 2 && !route.response_schema.empty()) {
      response["content"] = {{"application/json", {{"schema", Ref(route.response_schema)}}}};
    } else if (status == 200 && route.path == "/metrics") {
      response["content"] = {{"text/plain", {{"schema", {{"type", "string"}}}}}};
    } else if (status == 200 && route.path.size() > 7 &&
               route.path.compare(route.path.size() - 7, 7, "/events") == 0) {
      response["content"] = {{"text/event-stream", {{"schema", {{"type", "string"}}}}}};
    }
    responses[std::to_string(status)] = response;
  }
  operation["responses"] = responses;
  return operation;
}

// The schemas with the robot's plausible ranges (engine/robot.h) on its speed and acceleration
// members, so that the document states the limits the decoder applies.
json Schemas() {
  json schemas = json::parse(kSchemas);
  json& request = schemas["MissionRequest"]["properties"];
  auto bound = [](json* member, PlausibleRange range) {
    (*member)["minimum"] = range.min;
    (*member)["maximum"] = range.max;
    member->erase("exclusiveMinimum");
  };
  const std::pair<const char*, PlausibleRange> ranges[] = {
      {"max_speed_mps", RobotParams::kSpeedRangeMps},
      {"cruise_speed_mps", RobotParams::kSpeedRangeMps},
      {"max_angular_speed_radps", RobotParams::kAngularSpeedRangeRadps},
      {"max_accel_mps2", RobotParams::kAccelRangeMps2},
  };
  for (const auto& [name, range] : ranges) bound(&request["robot"]["properties"][name], range);
  bound(&request["cruise_speed_mps"], RobotParams::kSpeedRangeMps);
  return schemas;
}

}  // namespace

std::string BuildOpenApiDocument(const std::vector<Route>& routes) {
  json paths = json::object();
  for (const Route& route : routes) {
    std::string method = route.method;
    for (char& c : method) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    paths[route.path][method] = Operation(route);
  }
  json document = {
      {"openapi", "3.0.3"},
      {"info",
       {{"title", "Furrow fleet API"},
        {"version", "1"},
        {"description",
         "Fields, coverage missions, telemetry and reports for seeding robots. Errors are "
         "application/problem+json (RFC 9457) with a JSON pointer to the bad member."}}},
      {"servers", {{{"url", "/"}}}},
      {"security", {{{"bearer", json::array()}}}},
      {"paths", paths},
      {"components",
       {{"securitySchemes", {{"bearer", {{"type", "http"}, {"scheme", "bearer"}}}}},
        {"schemas", Schemas()}}}};
  return document.dump(2);
}

}  // namespace furrow::api
