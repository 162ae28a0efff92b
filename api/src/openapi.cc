// The OpenAPI 3.1 document (its schemas are JSON Schema 2020-12), built from the route table so
// that it cannot drift from the routes actually served; the schemas below describe the bodies.
#include <algorithm>
#include <nlohmann/json.hpp>

#include "api/codec.h"
#include "api/field_import.h"
#include "api/plan_params.h"
#include "routes.h"

namespace furrow::api {
namespace {

using nlohmann::json;

// The bodies' schemas, each response object with its `required` members. MissionRequest and
// PlanParams are added from the plan parameters' table (api/plan_params.h).
constexpr const char* kSchemas = R"json({
  "Problem": {"type": "object", "description": "RFC 9457 problem details",
    "required": ["type", "title", "status", "detail", "instance"],
    "properties": {"type": {"type": "string", "format": "uri-reference",
        "description": "the problem type: its page is served at this path (/docs/problems/<slug>)"},
      "title": {"type": "string"}, "status": {"type": "integer", "minimum": 400, "maximum": 599},
      "detail": {"type": "string"}, "instance": {"type": "string"},
      "pointer": {"type": "string", "description": "RFC 6901 pointer to the bad member"}}},
  "Health": {"type": "object", "required": ["status"],
    "properties": {"status": {"type": "string", "enum": ["ok"]}}},
  "Point": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2,
    "description": "[x, y] in metres, local frame (X east, Y north)"},
  "Ring": {"type": "array", "items": {"$ref": "#/components/schemas/Point"}, "minItems": 3},
  "NativeField": {"type": "object", "required": ["boundary"], "additionalProperties": false,
    "properties": {"name": {"type": "string", "maxLength": 200},
      "boundary": {"$ref": "#/components/schemas/Ring"},
      "obstacles": {"type": "array", "items": {"$ref": "#/components/schemas/Ring"}}}},
  "StoredField": {"type": "object", "required": ["name", "boundary", "obstacles"],
    "additionalProperties": false,
    "properties": {"name": {"type": "string", "maxLength": 200},
      "boundary": {"$ref": "#/components/schemas/Ring"},
      "obstacles": {"type": "array", "items": {"$ref": "#/components/schemas/Ring"}}}},
  "GeoJsonFieldFeature": {"type": "object", "required": ["type", "geometry"],
    "description": "RFC 7946 Feature with a WGS84 Polygon: first ring the boundary, further rings obstacles",
    "properties": {"type": {"type": "string", "enum": ["Feature"]},
      "properties": {"type": ["object", "null"], "properties": {"name": {"type": "string"}}},
      "geometry": {"type": "object", "required": ["type", "coordinates"],
        "properties": {"type": {"type": "string", "enum": ["Polygon", "MultiPolygon"]},
        "coordinates": {"type": "array", "items": {"type": "array",
          "items": {"type": "array", "items": {"type": "number"}}}}}}}},
  "GeoJsonFieldCollection": {"type": "object", "required": ["type", "features"],
    "description": "RFC 7946 FeatureCollection: its Polygon features, and each polygon of its MultiPolygon features, are the candidates ?feature= chooses from",
    "properties": {"type": {"type": "string", "enum": ["FeatureCollection"]},
      "features": {"type": "array", "items": {"type": "object"}}}},
  "GeoJsonFieldInput": {"oneOf": [{"$ref": "#/components/schemas/GeoJsonFieldFeature"},
    {"$ref": "#/components/schemas/GeoJsonFieldCollection"}]},
  "FieldInput": {"oneOf": [{"$ref": "#/components/schemas/NativeField"},
    {"$ref": "#/components/schemas/GeoJsonFieldFeature"},
    {"$ref": "#/components/schemas/GeoJsonFieldCollection"}]},
  "Field": {"type": "object", "required": ["id", "name", "created_at", "source", "field"],
    "properties": {"id": {"type": "integer"}, "name": {"type": "string"},
    "created_at": {"type": "string", "format": "date-time"},
    "source": {"type": "string", "enum": ["native", "geojson", "shapefile", "kml", "kmz",
      "geopackage", "isoxml"]},
    "field": {"$ref": "#/components/schemas/StoredField"},
    "area_m2": {"type": "number", "description": "free area (boundary minus obstacles), m^2"},
    "geojson": {"$ref": "#/components/schemas/GeoJsonFieldFeature"},
    "projection": {"type": "string", "description": "how local metres map to WGS84"},
    "warnings": {"type": "array", "description": "GeoJSON fields: what to check although the field was accepted (a clockwise boundary: lat/lon swapped?)",
      "items": {"type": "object", "required": ["pointer", "detail"],
        "properties": {"pointer": {"type": "string"}, "detail": {"type": "string"}}}}}},
  "FieldBatch": {"type": "object", "required": ["fields"], "properties": {
    "fields": {"type": "array", "items": {"$ref": "#/components/schemas/Field"}}}},
  "FieldCreated": {"anyOf": [{"$ref": "#/components/schemas/Field"},
    {"$ref": "#/components/schemas/FieldBatch"}], "description": "a Field, or with ?all=true a FieldBatch"},
  "FieldList": {"type": "object", "required": ["fields", "next_page_token"], "properties": {
    "fields": {"type": "array", "items": {"$ref": "#/components/schemas/Field"}},
    "next_page_token": {"type": ["string", "null"]}}},
  "MissionSummary": {"type": "object",
    "required": ["id", "name", "field_id", "status", "robot_id", "current_run_id",
      "created_at", "updated_at"],
    "properties": {"id": {"type": "integer"},
    "name": {"type": ["string", "null"], "description": "the name the planning request gave; null for none"},
    "field_id": {"type": "integer"},
    "status": {"type": "string", "enum": ["planned", "dispatched", "accepted", "running",
      "completed", "aborted", "cancelled"]},
    "robot_id": {"type": ["string", "null"]},
    "current_run_id": {"type": ["integer", "null"], "description": "the latest run (dispatch); null when never dispatched"},
    "created_at": {"type": "string", "format": "date-time"},
    "updated_at": {"type": "string", "format": "date-time"}}},
  "Segment": {"type": "object", "required": ["type", "kind", "start", "end", "length_m", "cell"],
    "additionalProperties": false,
    "description": "a piece of the path: a line, or an arc with center, radius_m and sweep_rad",
    "properties": {"type": {"type": "string", "enum": ["swath", "turn", "transit", "headland"]},
      "kind": {"type": "string", "enum": ["line", "arc"]},
      "start": {"$ref": "#/components/schemas/Point"}, "end": {"$ref": "#/components/schemas/Point"},
      "length_m": {"type": "number", "minimum": 0},
      "cell": {"type": "integer", "minimum": 0, "description": "the cell it covers; 0: none"},
      "center": {"$ref": "#/components/schemas/Point"},
      "radius_m": {"type": "number", "exclusiveMinimum": 0},
      "sweep_rad": {"type": "number", "description": "signed: positive counter-clockwise"},
      "reverse": {"type": "boolean", "description": "driven backwards (the body faces against the travel; absent: forwards); only for a robot with kinematics differential or reverse_allowed"}}},
  "MissionStats": {"type": "object", "additionalProperties": false,
    "required": ["path_length_m", "working_length_m", "turn_length_m", "transit_length_m",
      "coverage_ratio", "overlap_ratio", "planned_duration_s", "planning_ms",
      "non_working_paper_m", "non_working_ga_m", "turns", "cells"],
    "properties": {"path_length_m": {"type": "number", "minimum": 0},
      "working_length_m": {"type": "number", "minimum": 0, "description": "swaths and headland passes, m"},
      "turn_length_m": {"type": "number", "minimum": 0},
      "transit_length_m": {"type": "number", "minimum": 0},
      "coverage_ratio": {"type": "number", "minimum": 0, "description": "covered share of the free area"},
      "overlap_ratio": {"type": "number", "minimum": 0, "description": "area swept more than once, as a share of the covered area"},
      "planned_duration_s": {"type": "number", "minimum": 0},
      "planning_ms": {"type": "number", "minimum": 0},
      "non_working_paper_m": {"type": "number", "minimum": 0, "description": "turns and transits with the paper's cell walk, m"},
      "non_working_ga_m": {"type": "number", "minimum": 0, "description": "the same with the GA's order; 0 if it did not run"},
      "turns": {"type": "integer", "minimum": 0}, "cells": {"type": "integer", "minimum": 0},
      "min_clearance_m": {"type": "number", "description": "the body invariant: smallest distance from the robot's body swept along the mission to the boundary or an obstacle, m; at least the robot's clearance_m"},
      "min_clearance_at": {"$ref": "#/components/schemas/Point", "description": "where the body comes that close (local metres)"},
      "min_clearance_segment": {"type": "integer", "minimum": 0, "description": "index of the segment where it does"}}},
  "Cell": {"type": "object", "required": ["number", "area_m2", "neighbours", "polygon"],
    "additionalProperties": false,
    "properties": {"number": {"type": "integer", "minimum": 1},
      "area_m2": {"type": "number", "minimum": 0},
      "neighbours": {"type": "array", "items": {"type": "integer", "minimum": 1}},
      "polygon": {"type": "object", "required": ["outer", "holes"], "additionalProperties": false,
        "properties": {"outer": {"type": "array", "items": {"$ref": "#/components/schemas/Point"}},
          "holes": {"type": "array", "items": {"type": "array",
            "items": {"$ref": "#/components/schemas/Point"}}}}}}},
  "Mission": {"allOf": [{"$ref": "#/components/schemas/MissionSummary"}, {"type": "object",
    "description": "the planner's mission document",
    "required": ["field_name", "params", "segments", "stats", "cells", "order", "field"],
    "properties": {"field_name": {"type": "string"},
      "params": {"$ref": "#/components/schemas/PlanParams"},
      "segments": {"type": "array", "items": {"$ref": "#/components/schemas/Segment"}},
      "path": {"type": "array", "items": {"$ref": "#/components/schemas/Point"},
        "description": "the sampled path, metres rounded to 0.1 mm; absent with ?path=none"},
      "speeds_mps": {"type": "array", "items": {"type": "number"},
        "description":
          "the reference speed at each path sample, rounded to 0.1 mm/s; absent with ?path=none"},
      "stats": {"$ref": "#/components/schemas/MissionStats"},
      "cells": {"type": "array", "items": {"$ref": "#/components/schemas/Cell"}},
      "order": {"type": "array", "items": {"type": "integer", "minimum": 1},
        "description": "cell numbers in visit order"},
      "field": {"$ref": "#/components/schemas/StoredField"}}}]},
  "MissionFeatureCollection": {"type": "object", "required": ["type", "features", "crs_note"],
    "description": "RFC 7946 FeatureCollection: the field, the cells and the path's segments in driving order, each with properties.layer; [lon, lat] for a field posted as GeoJSON (with projection), else local [x, y] metres",
    "properties": {"type": {"type": "string", "enum": ["FeatureCollection"]},
      "projection": {"type": "string"}, "crs_note": {"type": "string"},
      "features": {"type": "array", "items": {"type": "object",
        "required": ["type", "geometry", "properties"],
        "properties": {"type": {"type": "string", "enum": ["Feature"]},
          "geometry": {"type": "object", "required": ["type", "coordinates"],
            "properties": {"type": {"type": "string"}, "coordinates": {"type": "array"}}},
          "properties": {"type": "object", "required": ["layer"],
            "properties": {"layer": {"type": "string"}}}}}}}},
  "MissionListItem": {"allOf": [{"$ref": "#/components/schemas/MissionSummary"}, {"type": "object",
    "description": "the summary with the mission document's field_name, params and stats",
    "required": ["field_name", "params", "stats"],
    "properties": {"field_name": {"type": "string"},
      "params": {"$ref": "#/components/schemas/PlanParams"},
      "stats": {"$ref": "#/components/schemas/MissionStats"}}}]},
  "MissionList": {"type": "object", "required": ["missions", "next_page_token"], "properties": {
    "missions": {"type": "array", "items": {"$ref": "#/components/schemas/MissionListItem"}},
    "next_page_token": {"type": ["string", "null"]}}},
  "TelemetrySample": {"type": "object",
    "required": ["seq", "t_s", "x_m", "y_m", "heading_rad", "speed_mps", "lateral_error_m",
      "heading_error_rad", "segment"],
    "properties": {"seq": {"type": "integer"},
    "t_s": {"type": "number"}, "x_m": {"type": "number"}, "y_m": {"type": "number"},
    "heading_rad": {"type": "number"}, "speed_mps": {"type": "number"},
    "lateral_error_m": {"type": "number"}, "heading_error_rad": {"type": "number"},
    "segment": {"type": "integer"},
    "path_s_m": {"type": ["number", "null"], "description": "arc length along the mission path of the robot tracker's reference (m); null in samples stored before robots reported it"}}},
  "Telemetry": {"type": "object", "required": ["mission_id", "run_id", "samples", "next_after_seq"],
    "properties": {"mission_id": {"type": "integer"},
    "run_id": {"type": ["integer", "null"], "description": "the run the samples belong to; null for a mission never dispatched"},
    "samples": {"type": "array", "items": {"$ref": "#/components/schemas/TelemetrySample"}},
    "next_after_seq": {"type": ["integer", "null"]},
    "downsampled_from": {"type": "integer", "description": "downsample=lttb: the samples read before downsampling"}}},
  "ErrorStats": {"type": "object", "required": ["rms", "p95", "max", "samples"],
    "additionalProperties": false,
    "properties": {"rms": {"type": "number"}, "p95": {"type": "number"}, "max": {"type": "number"},
      "samples": {"type": "integer", "minimum": 0}}},
  "RunMetrics": {"type": "object", "additionalProperties": false,
    "required": ["outcome", "planned_length_m", "tracked_length_m", "run_time_s", "lateral_m",
      "lateral_straights_m", "lateral_turns_m", "heading_rad", "heading_straights_rad",
      "heading_turns_rad", "actuator_saturation_share", "law_saturation_share",
      "settling_mean_m", "settling_max_m", "turns_left"],
    "properties": {"outcome": {"type": "string", "enum": ["reached_end", "lateral_error", "timeout", "incomplete"]},
      "planned_length_m": {"type": "number"}, "tracked_length_m": {"type": "number"},
      "run_time_s": {"type": "number"},
      "lateral_m": {"$ref": "#/components/schemas/ErrorStats"},
      "lateral_straights_m": {"$ref": "#/components/schemas/ErrorStats"},
      "lateral_turns_m": {"$ref": "#/components/schemas/ErrorStats"},
      "heading_rad": {"$ref": "#/components/schemas/ErrorStats"},
      "heading_straights_rad": {"$ref": "#/components/schemas/ErrorStats"},
      "heading_turns_rad": {"$ref": "#/components/schemas/ErrorStats"},
      "actuator_saturation_share": {"type": "number", "minimum": 0, "maximum": 1},
      "law_saturation_share": {"type": "number", "minimum": 0, "maximum": 1},
      "settling_mean_m": {"type": "number"}, "settling_max_m": {"type": "number"},
      "turns_left": {"type": "integer", "minimum": 0, "description": "the number of settling distances"}}},
  "Report": {"type": "object", "required": ["mission_id", "run_id", "status", "sample_count", "seq", "metrics",
    "pauses", "restarts", "as_seeded"],
    "properties": {"mission_id": {"type": "integer"},
    "run_id": {"type": ["integer", "null"], "description": "the run reported on; null for a mission never dispatched"},
    "status": {"type": "string", "description": "the run's status (the mission's when it has no run)"},
    "sample_count": {"type": "integer"},
    "path_position_count": {"type": "integer", "description": "samples with path_s_m, each measured at that arc length; the others are searched from the previous sample"},
    "seq": {"type": "object", "required": ["min", "max", "contiguous", "missing"],
      "description": "-1 for min, max and contiguous when there are none",
      "properties": {"min": {"type": "integer"},
      "max": {"type": "integer"}, "contiguous": {"type": "integer"},
      "missing": {"type": "integer"}}},
    "metrics": {"$ref": "#/components/schemas/RunMetrics"},
    "pauses": {"type": "object",
      "required": ["count", "time_paused_s", "paused_now", "intervals", "resumed_after_restart"],
      "description": "pauses of the latest dispatch, from the robot's confirmations",
      "properties": {"count": {"type": "integer"}, "time_paused_s": {"type": "number"},
      "paused_now": {"type": "boolean"},
      "intervals": {"type": "array", "items": {"type": "object",
        "required": ["paused_at", "resumed_at", "duration_s"],
        "properties": {"paused_at": {"type": "string", "format": "date-time"},
        "resumed_at": {"type": ["string", "null"], "format": "date-time"},
        "duration_s": {"type": ["number", "null"]}}}},
      "resumed_after_restart": {"type": "integer", "description": "times the agent restarted and went on from its progress file"}}},
    "restarts": {"type": "object", "required": ["count", "list"],
      "description": "the agent restarts the latest dispatch went on after (resumed_after_restart events)",
      "properties": {"count": {"type": "integer", "minimum": 0},
      "list": {"type": "array", "items": {"type": "object", "required": ["at", "path_s_m"],
        "properties": {"at": {"type": "string", "format": "date-time", "description": "when furrowd saw the restarted agent go on"},
        "path_s_m": {"type": ["number", "null"], "description": "the arc length it went on from; null for an earlier restart between two reports"}}}}}},
    "as_seeded": {"oneOf": [{"$ref": "#/components/schemas/AsSeeded"}, {"type": "null"}],
      "description": "the as-seeded map's figures (of the run and the runs it resumes); null while there is no telemetry"},
    "resumed_from_run_id": {"type": ["integer", "null"], "description": "the run this one resumes; null when it started afresh"},
    "path_progress": {"type": "object", "additionalProperties": false,
      "required": ["path_length_m", "start_s_m", "reached_s_m", "share_of_run"],
      "description": "how far along the path the run got, measured from where it started",
      "properties": {"path_length_m": {"type": "number"},
        "start_s_m": {"type": "number", "description": "arc length the run started at (0, or part-way for a resumed run)"},
        "reached_s_m": {"type": ["number", "null"], "description": "the largest path position of its stored samples; null before any"},
        "share_of_run": {"type": "number", "minimum": 0, "maximum": 1, "description": "(reached - start) / (length - start)"}}},
    "clearance": {"oneOf": [{"$ref": "#/components/schemas/TrackedClearance"}, {"type": "null"}],
      "description": "the tracked body's closest approach to the boundary or an obstacle; null before the first sample"}}},
  "TrackedClearance": {"type": "object", "additionalProperties": false,
    "required": ["min_clearance_m", "t_s", "at", "incursion", "area_outside_m2"],
    "description": "the robot's body (its outline, robot.footprint or the length_m x width_m box, around each reported pose) swept between consecutive samples, against the field's boundary and obstacles",
    "properties": {"min_clearance_m": {"type": "number", "description": "smallest distance to a wall, m; negative: how deep the body went beyond one"},
      "t_s": {"type": "number", "description": "time of the sample where it occurs"},
      "at": {"$ref": "#/components/schemas/Point", "description": "the body point nearest to (or deepest beyond) the wall, local metres"},
      "incursion": {"type": "boolean", "description": "the body crossed the boundary or entered an obstacle"},
      "area_outside_m2": {"type": "number", "minimum": 0, "description": "area of the swept body outside the free area"}}},
  "AsSeededArea": {"type": "object", "required": ["m2", "ha", "percent_of_field"],
    "additionalProperties": false,
    "properties": {"m2": {"type": "number", "minimum": 0}, "ha": {"type": "number", "minimum": 0},
      "percent_of_field": {"type": "number", "minimum": 0,
        "description": "of the field's free area (boundary minus obstacles)"}}},
  "AsSeeded": {"type": "object", "additionalProperties": false,
    "required": ["tool_width_m", "resolution_m", "field_free_area_m2", "intended_m2", "seeded",
      "missed", "seeded_twice", "largest_skip", "runs"],
    "description": "areas counted on a grid of resolution_m cells along the swaths, from the stored poses, the tool width and the tool-down state (down on swaths and headland passes)",
    "properties": {"tool_width_m": {"type": "number"}, "resolution_m": {"type": "number"},
      "field_free_area_m2": {"type": "number"},
      "intended_m2": {"type": "number", "description": "the free area the mission's path covers"},
      "seeded": {"$ref": "#/components/schemas/AsSeededArea"},
      "missed": {"$ref": "#/components/schemas/AsSeededArea"},
      "seeded_twice": {"$ref": "#/components/schemas/AsSeededArea"},
      "largest_skip": {"oneOf": [{"type": "null"}, {"type": "object",
        "required": ["width_m", "x_m", "y_m"], "additionalProperties": false,
        "properties": {"width_m": {"type": "number"}, "x_m": {"type": "number"},
          "y_m": {"type": "number"}, "lon": {"type": "number"}, "lat": {"type": "number"}}}],
        "description": "the widest skip (null when nothing was missed) and its place; lon/lat for a field posted as GeoJSON"},
      "runs": {"type": "array", "items": {"type": "integer"}, "description": "the runs mapped, oldest first: the run and those it resumes (resumed_from_run_id), so the map of a resumed run shows the whole field"}}},
  "AsSeededFeatureCollection": {"type": "object",
    "required": ["type", "features", "crs_note", "mission_id", "as_seeded"],
    "description": "RFC 7946 FeatureCollection: three Features with MultiPolygon geometry, properties.layer seeded, missed and seeded_twice with their m2, ha and percent_of_field; [lon, lat] for a field posted as GeoJSON (with projection), else local [x, y] metres",
    "properties": {"type": {"type": "string", "enum": ["FeatureCollection"]},
      "projection": {"type": "string"}, "crs_note": {"type": "string"},
      "mission_id": {"type": "integer"},
      "as_seeded": {"$ref": "#/components/schemas/AsSeeded"},
      "features": {"type": "array", "minItems": 3, "maxItems": 3, "items": {"type": "object",
        "required": ["type", "geometry", "properties"],
        "properties": {"type": {"type": "string", "enum": ["Feature"]},
          "geometry": {"type": "object", "required": ["type", "coordinates"],
            "properties": {"type": {"type": "string", "enum": ["MultiPolygon"]},
              "coordinates": {"type": "array"}}},
          "properties": {"type": "object", "required": ["layer", "m2", "ha", "percent_of_field"],
            "properties": {"layer": {"type": "string",
              "enum": ["seeded", "missed", "seeded_twice"]}}}}}}}},
  "Run": {"type": "object", "additionalProperties": false,
    "required": ["id", "mission_id", "status", "robot_id", "created_at", "started_at", "ended_at",
      "start_s_m", "sample_count", "resumed_from_run_id", "lateral_rms_m", "confirmed_s_m"],
    "description": "one dispatch of a mission",
    "properties": {"id": {"type": "integer"}, "mission_id": {"type": "integer"},
      "status": {"type": "string", "enum": ["planned", "dispatched", "accepted", "running",
        "completed", "aborted", "cancelled"]},
      "robot_id": {"type": ["string", "null"]},
      "created_at": {"type": "string", "format": "date-time", "description": "when it was dispatched"},
      "started_at": {"type": ["string", "null"], "format": "date-time", "description": "when it first went running"},
      "ended_at": {"type": ["string", "null"], "format": "date-time", "description": "when it completed, aborted or was cancelled"},
      "start_s_m": {"type": "number", "description": "arc length along the mission path the run starts at, m"},
      "sample_count": {"type": "integer", "minimum": 0, "description": "telemetry samples stored"},
      "resumed_from_run_id": {"type": ["integer", "null"], "description": "the run it continues; null when it starts afresh"},
      "lateral_rms_m": {"type": ["number", "null"], "description": "lateral error RMS of the kept report; null until the run has ended and its report is kept"},
      "confirmed_s_m": {"type": ["number", "null"], "description": "the last confirmed path position: the largest path_s_m of the stored samples, m; null while none carries one"}}},
  "RunList": {"type": "object", "required": ["mission_id", "runs"], "properties": {
    "mission_id": {"type": "integer"},
    "runs": {"type": "array", "items": {"$ref": "#/components/schemas/Run"}}}},
  "DispatchRequest": {"type": "object", "required": ["robot_id"], "additionalProperties": false,
    "properties": {"robot_id": {"type": "string", "minLength": 1}}},
  "ResumeRequest": {"type": "object", "additionalProperties": false,
    "description": "optional; resuming an aborted or cancelled run: where and by whom (a body makes the request a resume of the run, never the unpause of a paused one)",
    "properties": {"from_s_m": {"type": "number", "minimum": 0, "description": "start at this arc length along the path (at most its length) instead of the last confirmed position less the resume overlap, m"},
      "robot_id": {"type": "string", "minLength": 1, "description": "the run's robot (a run is resumed by the robot that drove it)"}}},
  "ResumeAnswer": {"allOf": [{"$ref": "#/components/schemas/MissionSummary"},
    {"type": "object", "description": "run: the new run when an aborted or cancelled run was resumed; absent for the unpause of a paused run",
      "properties": {"run": {"$ref": "#/components/schemas/Run"}}}]},
  "Robot": {"type": "object",
    "required": ["id", "status", "last_seen", "mission_id", "mode", "progress", "pose", "speed_mps"],
    "properties": {"id": {"type": "string"},
    "status": {"type": "string", "enum": ["online", "busy", "offline"]},
    "last_seen": {"type": ["string", "null"], "format": "date-time"},
    "mission_id": {"type": ["integer", "null"]},
    "mode": {"type": "string", "description": "the robot's own report: idle, accepted, running, paused, completed, aborted, cancelled"},
    "progress": {"type": "number", "minimum": 0, "maximum": 1},
    "pose": {"type": "object", "required": ["x_m", "y_m", "heading_rad"],
      "properties": {"x_m": {"type": "number"},
      "y_m": {"type": "number"}, "heading_rad": {"type": "number"},
      "lon": {"type": "number", "description": "WGS84, when the mission's field is geo-referenced"},
      "lat": {"type": "number", "description": "WGS84, when the mission's field is geo-referenced"}}},
    "speed_mps": {"type": "number"},
    "certificate": {"type": "object", "required": ["not_after"],
      "description": "with DDS Security: the robot's certificate",
      "properties": {"not_after": {"type": ["string", "null"]}}}}},
  "RobotList": {"type": "object", "required": ["robots"], "properties": {
    "robots": {"type": "array", "items": {"$ref": "#/components/schemas/Robot"}}}},
  "TokenRequest": {"type": "object", "required": ["role"], "additionalProperties": false,
    "properties": {"role": {"type": "string", "enum": ["viewer", "operator", "admin"]},
      "name": {"type": "string", "maxLength": 200}}},
  "Token": {"type": "object", "required": ["id", "name", "role", "created_at"],
    "properties": {"id": {"type": "integer"},
    "name": {"type": "string"}, "role": {"type": "string", "enum": ["viewer", "operator", "admin"]},
    "created_at": {"type": "string", "format": "date-time"}}},
  "CreatedToken": {"allOf": [{"$ref": "#/components/schemas/Token"}, {"type": "object",
    "required": ["token"],
    "properties": {"token": {"type": "string", "description": "the secret, shown once"}}}]},
  "TokenList": {"type": "object", "required": ["tokens"], "properties": {
    "tokens": {"type": "array", "items": {"$ref": "#/components/schemas/Token"}}}},
  "OpenApiDocument": {"type": "object", "required": ["openapi", "info", "paths"],
    "description": "this document", "properties": {"openapi": {"type": "string", "pattern": "^3\\.1\\."}}}
})json";

json Ref(const std::string& schema) {
  return {{"$ref", "#/components/schemas/" + schema}};
}

// A route's own statuses and those the server may answer to any request: a request it cannot
// parse or route (400), a header over its limit (431), a connection limit (429 from one address,
// 503 in all) or a shutdown (503), an unexpected error (500); and to a write, a body over its
// limit (413) and a full disk (507).
std::vector<int> DocumentedStatuses(const Route& route) {
  std::vector<int> statuses = route.statuses;
  statuses.insert(statuses.end(), {400, 429, 431, 500, 503});
  if (ChangesState(route.method)) statuses.insert(statuses.end(), {413, 507});
  std::sort(statuses.begin(), statuses.end());
  statuses.erase(std::unique(statuses.begin(), statuses.end()), statuses.end());
  return statuses;
}

// The {name} expressions of a route's path, each with whether it is a last "{name...}" that
// takes the rest of the path.
std::vector<std::pair<std::string, bool>> PathParameters(const std::string& path) {
  std::vector<std::pair<std::string, bool>> names;
  for (std::size_t open = path.find('{'); open != std::string::npos;
       open = path.find('{', open + 1)) {
    const std::size_t close = path.find('}', open);
    if (close == std::string::npos) break;
    std::string name = path.substr(open + 1, close - open - 1);
    const bool rest = name.size() > 3 && name.compare(name.size() - 3, 3, "...") == 0;
    if (rest) name.resize(name.size() - 3);
    names.emplace_back(name, rest);
  }
  return names;
}

// The schema of one of a route's media: its named schema, any JSON value for a JSON type, else
// a string.
json MediaSchema(const ResponseMedia& media) {
  if (!media.schema.empty()) return Ref(media.schema);
  const std::string& type = media.media_type;
  const bool is_json = type == "application/json" ||
                       (type.size() > 5 && type.compare(type.size() - 5, 5, "+json") == 0);
  json schema = {{"description", media.description}};
  if (!is_json) schema["type"] = "string";
  return schema;
}

// A success response's representations: application/json with the route's schema, then the
// route's other media.
json SuccessContent(const Route& route) {
  json content = json::object();
  if (!route.response_schema.empty()) {
    content["application/json"] = {{"schema", Ref(route.response_schema)}};
  }
  for (const ResponseMedia& media : route.media) {
    content[media.media_type] = {{"schema", MediaSchema(media)}};
  }
  return content;
}

// The route's media that answer error `status` too (ResponseMedia::error_statuses) into
// *response, beside its problem.
void AddErrorMedia(const Route& route, int status, json* response) {
  for (const ResponseMedia& media : route.media) {
    const std::vector<int>& statuses = media.error_statuses;
    if (std::find(statuses.begin(), statuses.end(), status) == statuses.end()) continue;
    (*response)["content"][media.media_type] = {{"schema", MediaSchema(media)}};
  }
}

json Operation(const Route& route) {
  json operation = {{"summary", route.summary}, {"operationId", route.method + " " + route.path}};
  if (!route.role) {
    operation["security"] = json::array();
  } else {
    operation["x-furrow-role"] = storage::RoleName(*route.role);
  }
  json parameters = json::array();
  for (const auto& [name, rest] : PathParameters(route.path)) {
    json parameter = {{"name", name}, {"in", "path"}, {"required", true}};
    if (rest) parameter["description"] = "the rest of the path, slashes included";
    const bool text_id = route.path.rfind("/v1/robots/", 0) == 0;  // robot ids are names
    parameter["schema"] = {{"type", name == "id" && !text_id ? "integer" : "string"}};
    parameters.push_back(parameter);
  }
  for (const std::string& name : route.query_params) {
    const bool is_text = name == "status" || name == "page_token" || name == "downsample" ||
                         name == "feature" || name == "path" || name == "frame";
    parameters.push_back({{"name", name},
                          {"in", "query"},
                          {"required", false},
                          {"schema",
                           {{"type", name == "all" ? "boolean"
                                     : is_text     ? "string"
                                                   : "integer"}}}});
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
      content["application/geo+json"] = {{"schema", Ref("GeoJsonFieldInput")}};
      // The field files: bytes, which OpenAPI 3.1 describes by the media type alone.
      for (const FieldFormat& format : FieldFormats()) {
        const std::string type(format.media_type);
        if (!content.contains(type)) content[type] = json::object();
      }
    }
    // POST /resume takes a body only to resume an ended run.
    operation["requestBody"] = {{"required", route.request_schema != "ResumeRequest"},
                                {"content", content}};
  }
  json responses = json::object();
  for (int status : DocumentedStatuses(route)) {
    json response = {{"description", ReasonPhrase(status)}};
    if (status >= 400) {
      response["content"] = {{"application/problem+json", {{"schema", Ref("Problem")}}}};
    } else if (status / 100 == 2 && (!route.response_schema.empty() || !route.media.empty())) {
      response["content"] = SuccessContent(route);
    }
    AddErrorMedia(route, status, &response);
    responses[std::to_string(status)] = response;
  }
  operation["responses"] = responses;
  return operation;
}

// A name by its rule (api/codec.h). The control-character rule is the pattern.
json NameSchema(const NameRule& rule, const std::string& description) {
  json schema = {{"type", "string"},
                 {"minLength", rule.min_chars},
                 {"maxLength", rule.max_chars},
                 {"description", description}};
  if (!rule.control_characters_allowed) schema["pattern"] = "^[^\\u0000-\\u001F\\u007F-\\u009F]*$";
  return schema;
}

// The schemas, with the plan parameters' from their table.
json Schemas() {
  json schemas = json::parse(kSchemas);
  json request = PlanParamsSchema(PlanParamsForm::kRequest);
  request["properties"]["field_id"] = {
      {"type", "integer"}, {"minimum", 1}, {"description", "the stored field to plan on"}};
  request["properties"]["name"] = NameSchema(kMissionNameRule, "the mission's name, one line");
  request["required"] = {"field_id"};
  request["description"] = "field_id plus the plan parameters, each optional over its default";
  schemas["MissionRequest"] = request;
  schemas["PlanParams"] = PlanParamsSchema(PlanParamsForm::kMission);
  schemas["MissionSummary"]["properties"]["name"]["maxLength"] = kMissionNameRule.max_chars;
  return schemas;
}

}  // namespace

std::string OpenApiPath(const std::string& route_path) {
  constexpr std::string_view kRest = "...}";
  if (route_path.size() < kRest.size() ||
      route_path.compare(route_path.size() - kRest.size(), kRest.size(), kRest) != 0) {
    return route_path;
  }
  return route_path.substr(0, route_path.size() - kRest.size()) + "}";
}

std::string BuildOpenApiDocument(const std::vector<Route>& routes) {
  json paths = json::object();
  for (const Route& route : routes) {
    std::string method = route.method;
    for (char& c : method) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    paths[OpenApiPath(route.path)][method] = Operation(route);
  }
  json document = {
      {"openapi", "3.1.0"},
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
