// The plan parameters of a mission request, described once: each one's JSON name, type, unit,
// default, bounds and meaning.
//
// Contract: this table is what PlanParamsFromJson() decodes (which members exist, their types and
// bounds, in this order), what the OpenAPI document states (the MissionRequest and PlanParams
// schemas) and what docs/api.md lists (PlanParamsMarkdown(), checked by a test). Bounds are the
// engine's constants (RobotParams' plausible ranges, PlanParams' GA and sampling bounds) or, for
// the decoder's own floor on the sample step, kMinSampleStepM; defaults are a default
// PlanParams' values.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "engine/mission.h"

namespace furrow::api {

// The least sample step a request may ask for: finer steps make paths of millions of samples
// without a better plan.
inline constexpr double kMinSampleStepM = 1e-3;

// Where a parameter's value lives; its JSON type follows: number, integer, boolean, the seed
// (an integer), the order ("paper" or "ga"), the sweep angle (a number or "auto"), the robot
// object, or a member of the robot: a number (in robot {...}, or its top-level shorthand), the
// kinematics ("car" or "differential"), a boolean or the footprint (an array of [x, y]).
using PlanParamTarget = std::variant<
    double PlanParams::*, int PlanParams::*, bool PlanParams::*, std::uint64_t PlanParams::*,
    CellOrderMethod PlanParams::*, std::optional<double> PlanParams::*, RobotParams PlanParams::*,
    double RobotParams::*, Kinematics RobotParams::*, bool RobotParams::*, Ring RobotParams::*>;

struct ParamBound {
  double value = 0;
  bool exclusive = false;
};

struct PlanParamDescriptor {
  const char* name;  // the JSON key: in the request, or in its robot object
  PlanParamTarget target;
  const char* unit;  // "m", "m/s", ...; "" for none
  std::optional<ParamBound> min;
  std::optional<ParamBound> max;
  std::string description;
  // Why the bounds are what they are, when the description does not say (else nullptr).
  const char* bounds_reason = nullptr;
  // A top-level shorthand for a member of robot {...}: that member's name (else nullptr).
  const char* robot_member = nullptr;
};

// The request's parameters in decoding order: robot {...} and its top-level shorthands among
// them.
const std::vector<PlanParamDescriptor>& PlanParamDescriptors();
// The members of robot {...}, in decoding order.
const std::vector<PlanParamDescriptor>& RobotParamDescriptors();

// The seed's own bound beside the table's: a JSON integer the decoder reads as int64.
inline constexpr std::int64_t kMaxSeed = INT64_MAX;

// The bounds in words, for error details: "within [0.05, 10] m/s, a field robot's plausible
// range", "greater than 0 m"; "" for none.
std::string PlanParamBoundsText(const PlanParamDescriptor& descriptor);

// The value of the parameter in `params` as JSON (the robot object in full).
nlohmann::json PlanParamValue(const PlanParamDescriptor& descriptor, const PlanParams& params);

// JSON Schema 2020-12 (OpenAPI 3.1) of the parameters: for a request (every member optional,
// with its default; unknown members refused), or for a mission's `params` (every member
// present, as PlanParamsToJson() writes them).
enum class PlanParamsForm { kRequest, kMission };
nlohmann::json PlanParamsSchema(PlanParamsForm form);

// The Markdown table of the parameters (name, type, unit, default, minimum, maximum,
// description; robot members as robot.<member>), as docs/api.md holds it.
std::string PlanParamsMarkdown();

}  // namespace furrow::api
