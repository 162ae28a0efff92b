#include "api/plan_params.h"

#include <limits>
#include <sstream>
#include <type_traits>

namespace furrow::api {

namespace {

using json = nlohmann::json;

constexpr ParamBound kPositive{0, true};
constexpr ParamBound Inclusive(double value) {
  return {value, false};
}

const char* kPlausible = "a field robot's plausible range";

template <typename Member>
constexpr bool Is(const PlanParamTarget& target) {
  return std::holds_alternative<Member>(target);
}

// "0.05", "10", "0.001": the fewest decimals that read back as the same double.
std::string Number(double value) {
  std::string text;
  for (int decimals = 0; decimals <= std::numeric_limits<double>::max_digits10; ++decimals) {
    std::ostringstream out;
    out << std::fixed;
    out.precision(decimals);
    out << value;
    text = out.str();
    if (std::stod(text) == value) break;
  }
  return text;
}

bool IsBoolean(const PlanParamTarget& target) {
  return Is<bool PlanParams::*>(target) || Is<bool RobotParams::*>(target);
}

bool IsInteger(const PlanParamTarget& target) {
  return Is<int PlanParams::*>(target) || Is<std::uint64_t PlanParams::*>(target);
}

// A bound as JSON: an integer for integer parameters.
json BoundJson(const PlanParamTarget& target, double value) {
  if (IsInteger(target)) return static_cast<std::int64_t>(value);
  return value;
}

std::string TypeName(const PlanParamTarget& target) {
  if (IsInteger(target)) return "integer";
  if (IsBoolean(target)) return "boolean";
  if (Is<CellOrderMethod PlanParams::*>(target) || Is<Kinematics RobotParams::*>(target)) {
    return "string";
  }
  if (Is<Ring RobotParams::*>(target)) return "array of [x, y]";
  if (Is<std::optional<double> PlanParams::*>(target)) return "number or \"auto\"";
  if (Is<RobotParams PlanParams::*>(target)) return "object";
  return "number";
}

std::string Description(const PlanParamDescriptor& d, bool with_unit) {
  std::string text = d.description;
  if (with_unit && *d.unit != '\0') text += " (" + std::string(d.unit) + ")";
  if (d.bounds_reason != nullptr) text += "; bounds: " + std::string(d.bounds_reason);
  return text;
}

json ParamSchema(const PlanParamDescriptor& d, PlanParamsForm form) {
  const PlanParamTarget& t = d.target;
  json schema = json::object();
  if (Is<CellOrderMethod PlanParams::*>(t)) {
    schema = {
        {"type", "string"},
        {"enum", {CellOrderName(CellOrderMethod::kPaper), CellOrderName(CellOrderMethod::kGa)}}};
  } else if (Is<Kinematics RobotParams::*>(t)) {
    schema = {
        {"type", "string"},
        {"enum", {KinematicsName(Kinematics::kCar), KinematicsName(Kinematics::kDifferential)}}};
  } else if (Is<Ring RobotParams::*>(t)) {
    const json point = {
        {"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 2}, {"maxItems", 2}};
    schema = {{"type", "array"},
              {"items", point},
              {"minItems", 3},
              {"maxItems", RobotParams::kMaxFootprintVertices}};
  } else if (IsBoolean(t)) {
    schema = {{"type", "boolean"}};
  } else if (Is<std::optional<double> PlanParams::*>(t)) {
    // A mission records the angle used; a request may leave it to the planner.
    schema = form == PlanParamsForm::kMission
                 ? json{{"type", "number"}}
                 : json{{"oneOf", {{{"type", "number"}}, {{"const", "auto"}}}}};
  } else if (Is<RobotParams PlanParams::*>(t)) {
    json properties = json::object();
    json required = json::array();
    for (const PlanParamDescriptor& member : RobotParamDescriptors()) {
      properties[member.name] = ParamSchema(member, form);
      required.push_back(member.name);
    }
    schema = {{"type", "object"}, {"additionalProperties", false}, {"properties", properties}};
    if (form == PlanParamsForm::kMission) schema["required"] = required;
  } else {
    schema = {{"type", TypeName(t)}};
  }
  if (d.min) {
    schema[d.min->exclusive ? "exclusiveMinimum" : "minimum"] = BoundJson(t, d.min->value);
  }
  if (Is<std::uint64_t PlanParams::*>(t)) {
    schema["maximum"] = kMaxSeed;  // exactly: a double would round it up
  } else if (d.max) {
    schema[d.max->exclusive ? "exclusiveMaximum" : "maximum"] = BoundJson(t, d.max->value);
  }
  schema["description"] = Description(d, true);
  if (form == PlanParamsForm::kRequest && !Is<RobotParams PlanParams::*>(t)) {
    schema["default"] = PlanParamValue(d, PlanParams{});
  }
  return schema;
}

std::string BoundCell(const PlanParamDescriptor& d, const std::optional<ParamBound>& bound) {
  if (!bound) return "";
  const std::string value = IsInteger(d.target)
                                ? std::to_string(static_cast<std::int64_t>(bound->value))
                                : Number(bound->value);
  return bound->exclusive ? value + " (exclusive)" : value;
}

std::string DefaultCell(const json& value) {
  if (value.is_number_float()) return "`" + Number(value.get<double>()) + "`";
  return "`" + value.dump() + "`";
}

// Markdown table cells may not hold a bare "|".
std::string Cell(std::string text) {
  std::string out;
  for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

void MarkdownRow(const std::string& name, const PlanParamDescriptor& d, std::string* out) {
  std::string default_cell;
  if (!Is<RobotParams PlanParams::*>(d.target)) {
    default_cell = DefaultCell(PlanParamValue(d, PlanParams{}));
  }
  *out +=
      "| `" + name + "` | " + Cell(TypeName(d.target)) + " | " + d.unit + " | " + default_cell +
      " | " + BoundCell(d, d.min) + " | " +
      (Is<std::uint64_t PlanParams::*>(d.target) ? std::to_string(kMaxSeed) : BoundCell(d, d.max)) +
      " | " + Cell(Description(d, false)) + " |\n";
}

// A top-level shorthand for a robot member: the member's type, unit and bounds.
PlanParamDescriptor Shorthand(const char* name, const char* robot_member) {
  for (const PlanParamDescriptor& member : RobotParamDescriptors()) {
    if (std::string(member.name) == robot_member) {
      PlanParamDescriptor shorthand = member;
      shorthand.name = name;
      shorthand.robot_member = member.name;
      shorthand.description = "the same as robot." + std::string(robot_member) +
                              " (they must agree when both are given)";
      return shorthand;
    }
  }
  return {};  // not reached: every shorthand names a member
}

}  // namespace

const std::vector<PlanParamDescriptor>& RobotParamDescriptors() {
  using R = RobotParams;
  static const auto* table = new std::vector<PlanParamDescriptor>{
      {"width_m", &R::width_m, "m", kPositive, std::nullopt,
       "footprint width; the planner keeps half of it clear on each side"},
      {"length_m", &R::length_m, "m", kPositive, std::nullopt, "body length"},
      {"wheelbase_m", &R::wheelbase_m, "m", kPositive, std::nullopt, "front to rear axle"},
      {"max_speed_mps", &R::max_speed_mps, "m/s", Inclusive(R::kSpeedRangeMps.min),
       Inclusive(R::kSpeedRangeMps.max), "top speed", kPlausible},
      {"max_angular_speed_radps", &R::max_angular_speed_radps, "rad/s",
       Inclusive(R::kAngularSpeedRangeRadps.min), Inclusive(R::kAngularSpeedRangeRadps.max),
       "top yaw rate", kPlausible},
      {"min_turn_radius_m", &R::min_turn_radius_m, "m", kPositive, std::nullopt,
       "tightest turn the robot drives"},
      {"cruise_speed_mps", &R::cruise_speed_mps, "m/s", Inclusive(R::kSpeedRangeMps.min),
       Inclusive(R::kSpeedRangeMps.max), "speed on the swaths, at most max_speed_mps", kPlausible},
      {"max_accel_mps2", &R::max_accel_mps2, "m/s^2", Inclusive(R::kAccelRangeMps2.min),
       Inclusive(R::kAccelRangeMps2.max), "bounds the speed profile's ramps", kPlausible},
      {"kinematics", &R::kinematics, "", std::nullopt, std::nullopt,
       "\"car\" (front-steered: min_turn_radius_m, max_steering_rate_radps, reverse only if "
       "reverse_allowed) or \"differential\" (may pivot on the spot)"},
      {"reverse_allowed", &R::reverse_allowed, "", std::nullopt, std::nullopt,
       "car: may the robot drive backwards"},
      {"max_steering_rate_radps", &R::max_steering_rate_radps, "rad/s",
       Inclusive(R::kAngularSpeedRangeRadps.min), Inclusive(R::kAngularSpeedRangeRadps.max),
       "car: front-wheel steering rate", kPlausible},
      {"footprint", &R::footprint, "m", std::nullopt, std::nullopt,
       "body outline in the robot frame (x forward, y left) around the reference point (car: the "
       "middle of the rear axle; differential: of the drive axle); a simple polygon containing "
       "it, within width_m across and length_m along; default the box length_m x width_m with "
       "the axles centred (car) or centred on the axle (differential)"},
      {"clearance_m", &R::clearance_m, "m", Inclusive(0), std::nullopt,
       "safety margin between the body and the boundary or obstacles"},
  };
  return *table;
}

const std::vector<PlanParamDescriptor>& PlanParamDescriptors() {
  using P = PlanParams;
  static const auto* table = new std::vector<PlanParamDescriptor>{
      {"swath_width_m", &P::swath_width_m, "m", kPositive, std::nullopt,
       "working width: the spacing of the swaths"},
      {"sweep_angle_deg", &P::sweep_angle_deg, "deg", std::nullopt, std::nullopt,
       "swath direction, counter-clockwise from +X (east); \"auto\": the planner picks the "
       "angle with the least turning"},
      {"order", &P::order, "", std::nullopt, std::nullopt,
       "cell order: \"paper\" (the paper's walk) or \"ga\" (a genetic algorithm's shorter walk)"},
      {"seed", &P::seed, "", Inclusive(0), std::nullopt, "the genetic algorithm's random seed"},
      {"robot", &P::robot, "", std::nullopt, std::nullopt,
       "the robot: the members robot.* below, each optional"},
      Shorthand("robot_width_m", "width_m"),
      Shorthand("min_turn_radius_m", "min_turn_radius_m"),
      Shorthand("cruise_speed_mps", "cruise_speed_mps"),
      {"headlands", &P::headlands, "", std::nullopt, std::nullopt,
       "passes along the cell walls that the turns leave uncovered"},
      {"measure_coverage", &P::measure_coverage, "", std::nullopt, std::nullopt,
       "measure the covered and overlapping shares of the field (stats.coverage_ratio, "
       "stats.overlap_ratio)"},
      {"sample_step_m", &P::sample_step_m, "m", Inclusive(kMinSampleStepM),
       Inclusive(P::kMaxSampleStepM), "spacing of the path's samples"},
      {"ga_population", &P::ga_population, "", Inclusive(P::kMinGaPopulation),
       Inclusive(P::kMaxGaPopulation), "the genetic algorithm's population (two parents at least)"},
      {"ga_generations", &P::ga_generations, "", Inclusive(0), Inclusive(P::kMaxGaGenerations),
       "the genetic algorithm's generations; 0 keeps its seed order"},
  };
  return *table;
}

std::string PlanParamBoundsText(const PlanParamDescriptor& d) {
  std::string text;
  if (d.min && d.max) {
    text = "within " + std::string(d.min->exclusive ? "(" : "[") + Number(d.min->value) + ", " +
           Number(d.max->value) + (d.max->exclusive ? ")" : "]");
  } else if (d.min) {
    text = (d.min->exclusive ? "greater than " : "at least ") + Number(d.min->value);
  } else if (d.max) {
    text = (d.max->exclusive ? "less than " : "at most ") + Number(d.max->value);
  }
  if (*d.unit != '\0') text += " " + std::string(d.unit);
  if (d.bounds_reason != nullptr) text += ", " + std::string(d.bounds_reason);
  return text;
}

json PlanParamValue(const PlanParamDescriptor& descriptor, const PlanParams& params) {
  return std::visit(
      [&params](auto member) -> json {
        using Member = decltype(member);
        if constexpr (std::is_same_v<Member, double RobotParams::*> ||
                      std::is_same_v<Member, bool RobotParams::*>) {
          return params.robot.*member;
        } else if constexpr (std::is_same_v<Member, Kinematics RobotParams::*>) {
          return KinematicsName(params.robot.*member);
        } else if constexpr (std::is_same_v<Member, Ring RobotParams::*>) {
          json outline = json::array();  // the outline in use: the footprint or the box
          for (const Vec2& p : params.robot.Outline()) outline.push_back({p.x(), p.y()});
          return outline;
        } else if constexpr (std::is_same_v<Member, RobotParams PlanParams::*>) {
          json robot = json::object();
          for (const PlanParamDescriptor& d : RobotParamDescriptors()) {
            robot[d.name] = PlanParamValue(d, params);
          }
          return robot;
        } else if constexpr (std::is_same_v<Member, CellOrderMethod PlanParams::*>) {
          return CellOrderName(params.*member);
        } else if constexpr (std::is_same_v<Member, std::optional<double> PlanParams::*>) {
          return params.*member ? json(*(params.*member)) : json("auto");
        } else {
          return params.*member;
        }
      },
      descriptor.target);
}

json PlanParamsSchema(PlanParamsForm form) {
  json properties = json::object();
  json required = json::array();
  for (const PlanParamDescriptor& d : PlanParamDescriptors()) {
    properties[d.name] = ParamSchema(d, form);
    required.push_back(d.name);
  }
  json schema = {{"type", "object"}, {"properties", properties}};
  if (form == PlanParamsForm::kMission) {
    schema["required"] = required;
    schema["description"] = "the plan parameters as used";
  } else {
    schema["additionalProperties"] = false;
    schema["description"] = "the plan parameters; each optional, over its default";
  }
  return schema;
}

std::string PlanParamsMarkdown() {
  std::string out =
      "| name | type | unit | default | minimum | maximum | description |\n"
      "| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const PlanParamDescriptor& d : PlanParamDescriptors()) {
    MarkdownRow(d.name, d, &out);
    if (Is<RobotParams PlanParams::*>(d.target)) {
      for (const PlanParamDescriptor& member : RobotParamDescriptors()) {
        MarkdownRow("robot." + std::string(member.name), member, &out);
      }
    }
  }
  return out;
}

}  // namespace furrow::api
