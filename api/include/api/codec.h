// JSON codecs for fields, plan parameters and missions, shared by the `furrow` command and the
// HTTP daemon.
//
// Contract: no function here throws. Decoders return an ApiResult<T> holding either the value
// or an ApiError: a status code, an RFC 6901 JSON pointer to the offending member (empty for the
// whole document) and a one-line detail naming the problem. Decoders are strict: a wrong type,
// a non-finite number, an out-of-range value or an unknown member (in fields and plan
// parameters) is an error; the first offending member found is reported (members are checked in
// key order, since JSON objects are unordered).
// Encoders always succeed and produce the formats documented in the README ("Mission JSON"):
//  - segment geometry, stats, params and cell polygons at full double precision (so a mission
//    survives a round trip exactly);
//  - the sampled `path` rounded to 1e-4 m and `speeds_mps` to 1e-4 m/s, to keep files small.
// MissionFromJson() never trusts the file's `path`: it rebuilds the samples from the segments
// with furrow::SamplePath(segments, params.robot, params.sample_step_m).
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "engine/body_clearance.h"
#include "engine/field.h"
#include "engine/metrics.h"
#include "engine/mission.h"
#include "engine/status.h"

namespace furrow::api {

inline constexpr std::size_t kMaxFieldNameLength = 200;

// What a name a person gives (a field's, a mission's) may be: a JSON string of min_chars to
// max_chars characters (Unicode code points), and, unless allowed, without control characters
// (U+0000-U+001F, U+007F-U+009F).
struct NameRule {
  std::size_t min_chars = 0;
  std::size_t max_chars = 0;
  bool control_characters_allowed = true;
};
// A field's name may be empty and keeps what an imported file's name holds.
inline constexpr NameRule kFieldNameRule{0, kMaxFieldNameLength, true};
// A mission's name is shown in lists and titles: one line of 1-120 characters.
inline constexpr NameRule kMissionNameRule{1, 120, false};

struct ApiError {
  StatusCode code = StatusCode::kInvalidArgument;
  std::string pointer;  // RFC 6901 pointer to the bad member, e.g. "/obstacles/1/3"; "" = root
  std::string detail;   // one line, without the pointer

  // "pointer: detail", or just the detail when the pointer is empty.
  std::string ToString() const;
  Status ToStatus() const { return Status(code, ToString()); }
};

// Holds a T or an ApiError. Accessing value() of a failed result is a programming error.
template <typename T>
class ApiResult : public ValueOr<T, ApiError> {
 public:
  using ValueOr<T, ApiError>::ValueOr;
  const ApiError& error() const { return this->error_value(); }
};

// The name in `value` if it follows `rule`; else the error at `pointer`: kInvalidArgument for
// a value that is not a string, an empty one or a control character, kOutOfRange for one that
// is too long.
ApiResult<std::string> NameFromJson(const nlohmann::json& value, const std::string& pointer,
                                    const NameRule& rule);

// Escapes one reference token for a JSON pointer ("~" -> "~0", "/" -> "~1").
std::string EscapePointerToken(std::string_view token);

// Parses JSON text. Errors: kInvalidArgument, pointer "", detail with the byte offset, for bad
// syntax; kOutOfRange with the pointer to the number for a number that overflows a double
// (valid syntax, but not a finite number); kInvalidArgument with the pointer to the member for
// the first member whose object already has its key (RFC 8259 leaves duplicates to the reader:
// every document the daemon and the `furrow` command read is refused rather than guessed at).
ApiResult<nlohmann::json> ParseJson(std::string_view text);
// True for ParseJson's bad-syntax error (no pointer); false for a value that parses but is not
// acceptable (an overflowing number, a duplicate key), which a member is to blame for.
bool IsJsonSyntaxError(const ApiError& error);

// The JSON pointer of an engine ErrorLocation in the request or document it came from:
// /boundary, /obstacles, /obstacles/N, /segments/K/<member>, or the parameter's
// (robot.clearance_m -> /robot/clearance_m). A vertex is not included.
std::string LocationPointer(const ErrorLocation& where);

// Maps an engine Status from ValidateField() to an ApiError: the pointer from its location
// ("/boundary", "/obstacles/N", with the vertex K appended as "/K") and the location's detail;
// a status without a location keeps its message and no pointer.
ApiError FieldErrorFromStatus(const Status& status);

// Decodes {"name": "...", "boundary": [[x,y],...], "obstacles": [[[x,y],...], ...]} (name and
// obstacles optional), then checks it with furrow::ValidateField(field, limits). Returns the
// field as given (not normalised); the planner normalises it itself.
ApiResult<Field> FieldFromJson(const nlohmann::json& json, const FieldLimits& limits = {});
// The structural half of FieldFromJson(): types and shapes only, no geometric validation.
ApiResult<Field> FieldFromJsonUnchecked(const nlohmann::json& json);
nlohmann::json FieldToJson(const Field& field);

// Decodes plan parameters over `defaults`: the members of api/plan_params.h's table (all
// optional; their types, bounds and order there), robot {...} among them, whose top-level
// shorthands robot_width_m, min_turn_radius_m and cruise_speed_mps must agree with it. Numbers
// must be finite; a value outside its bounds is kOutOfRange with a detail stating them ("must
// be positive", kInvalidArgument, for the lengths). The robot's own rules (RobotParams::Check():
// cruise_speed_mps at most max_speed_mps) follow, pointing at the member or at the shorthand
// that set it. The GA bounds are the planner's own, so that every decoded set plans and every
// plan decodes.
ApiResult<PlanParams> PlanParamsFromJson(const nlohmann::json& json,
                                         const PlanParams& defaults = {});
// The `params` object of a mission: every key PlanParamsFromJson() reads, robot in full.
nlohmann::json PlanParamsToJson(const PlanParams& params);

nlohmann::json SegmentToJson(const Segment& segment);
nlohmann::json StatsToJson(const MissionStats& stats);
nlohmann::json CellToJson(const Cell& cell);

struct MissionJsonOptions {
  bool include_path = true;      // `path` and `speeds_mps`
  const Field* field = nullptr;  // when set, the field is embedded under `field`
};

// The mission document: field_name, params, segments, path, speeds_mps,
// stats, cells, order (and `field` when options.field is set).
nlohmann::json MissionToJson(const Mission& mission, const MissionJsonOptions& options = {});
// The `path` and `speeds_mps` members' items for samples [begin, end) of `path`, as
// MissionToJson writes them, for writers that emit a long path a piece at a time.
nlohmann::json PathPointsToJson(const std::vector<PathSample>& path, std::size_t begin,
                                std::size_t end);
nlohmann::json PathSpeedsToJson(const std::vector<PathSample>& path, std::size_t begin,
                                std::size_t end);

// The metrics of a run (simulated or tracked): outcome (RunOutcomeName), planned_length_m,
// tracked_length_m, run_time_s; the error statistics lateral_m, lateral_straights_m,
// lateral_turns_m (m) and heading_rad, heading_straights_rad, heading_turns_rad (rad), each
// {rms, p95, max, samples}; actuator_saturation_share, law_saturation_share (0..1);
// settling_mean_m, settling_max_m (m) and turns_left (the number of settling distances).
nlohmann::json RunMetricsToJson(const RunMetrics& metrics);
// A tracked run's body clearance (schema TrackedClearance); null when nothing was measured.
nlohmann::json BodyClearanceToJson(const BodyClearance& clearance);

// Decodes a mission document: params and segments required (segments non-empty, contiguous
// within 1 mm, each consistent with its own geometry within 1 mm); field_name, stats, cells and
// order restored when present. Missing stats are recomputed from the segments and the path.
// Unknown top-level members are ignored (newer writers may add some); `path` and
// `speeds_mps` are ignored and rebuilt; segments whose path would have more samples than a plan
// may make (PlanLimits::max_path_samples, engine/planner.h) are kOutOfRange at /segments.
// With sample_path false the path is left empty (its size is still checked): for readers that
// need the segments alone (a dispatch, a GeoJSON render) or sample them a window at a time (a
// JSON or CSV read, furrow::PathWindowSampler), sampling a whole-field path is most of the
// cost. Stats missing from the document are then computed a window at a time, to the same bits.
struct MissionDecodeOptions {
  bool sample_path = true;
};
ApiResult<Mission> MissionFromJson(const nlohmann::json& json,
                                   const MissionDecodeOptions& options = {});

}  // namespace furrow::api
