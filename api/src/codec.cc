#include "api/codec.h"

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "api/plan_params.h"
#include "engine/path.h"
#include "engine/planner.h"
#include "guard.h"

namespace furrow::api {

namespace {

using json = nlohmann::json;
using MaybeError = std::optional<ApiError>;

constexpr double kPathScalePerM = 1e4;     // path rounded to 0.1 mm
constexpr double kSpeedScalePerMps = 1e4;  // speeds rounded to 0.1 mm/s

ApiError Error(std::string pointer, std::string detail,
               StatusCode code = StatusCode::kInvalidArgument) {
  return ApiError{code, std::move(pointer), std::move(detail)};
}

std::string Child(const std::string& pointer, std::string_view token) {
  return pointer + "/" + EscapePointerToken(token);
}
std::string Child(const std::string& pointer, std::size_t index) {
  return pointer + "/" + std::to_string(index);
}

// A JSON-quoted, single-line rendering of user text (control characters escaped).
std::string Quote(const std::string& text) {
  return json(text).dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string Describe(const json& j) {
  return std::string(j.type_name());
}

// Replaces line breaks and other control characters so a detail stays on one line.
std::string OneLine(std::string text) {
  for (char& c : text) {
    if (std::iscntrl(static_cast<unsigned char>(c))) c = ' ';
  }
  return text;
}

// Hex-escapes bytes outside printable ASCII: parse errors quote raw input, which may not even be
// UTF-8.
std::string AsciiOnly(const std::string& text) {
  static const char* kHex = "0123456789abcdef";
  std::string out;
  for (unsigned char c : text) {
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

MaybeError ReadNumber(const json& j, const std::string& pointer, double* out) {
  if (!j.is_number()) return Error(pointer, "must be a number, not " + Describe(j));
  const double value = j.get<double>();
  if (!std::isfinite(value)) return Error(pointer, "must be a finite number");
  *out = value;
  return std::nullopt;
}

MaybeError ReadPositive(const json& j, const std::string& pointer, double* out) {
  double value = 0;
  if (MaybeError e = ReadNumber(j, pointer, &value)) return e;
  if (value <= 0) return Error(pointer, "must be positive");
  *out = value;
  return std::nullopt;
}

MaybeError ReadNonNegative(const json& j, const std::string& pointer, double* out) {
  double value = 0;
  if (MaybeError e = ReadNumber(j, pointer, &value)) return e;
  if (value < 0) return Error(pointer, "must not be negative");
  *out = value;
  return std::nullopt;
}

// An integer in [min, max]. Accepts JSON integers and floats with an integral value.
MaybeError ReadInteger(const json& j, const std::string& pointer, std::int64_t min,
                       std::int64_t max, std::int64_t* out) {
  std::int64_t value = 0;
  if (j.is_number_unsigned()) {
    const std::uint64_t u = j.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      return Error(pointer, "must be at most " + std::to_string(max), StatusCode::kOutOfRange);
    }
    value = static_cast<std::int64_t>(u);
  } else if (j.is_number_integer()) {
    value = j.get<std::int64_t>();
  } else if (j.is_number_float()) {
    const double d = j.get<double>();
    if (!std::isfinite(d) || std::floor(d) != d || std::abs(d) > 9007199254740992.0) {
      return Error(pointer, "must be an integer");
    }
    value = static_cast<std::int64_t>(d);
  } else {
    return Error(pointer, "must be an integer, not " + Describe(j));
  }
  if (value < min) {
    return Error(
        pointer,
        min == 0 ? std::string("must not be negative") : "must be at least " + std::to_string(min),
        min == 0 ? StatusCode::kInvalidArgument : StatusCode::kOutOfRange);
  }
  if (value > max) {
    return Error(pointer, "must be at most " + std::to_string(max), StatusCode::kOutOfRange);
  }
  *out = value;
  return std::nullopt;
}

MaybeError ReadInt(const json& j, const std::string& pointer, int min, int max, int* out) {
  std::int64_t value = 0;
  if (MaybeError e = ReadInteger(j, pointer, min, max, &value)) return e;
  *out = static_cast<int>(value);
  return std::nullopt;
}

MaybeError ReadBool(const json& j, const std::string& pointer, bool* out) {
  if (!j.is_boolean()) return Error(pointer, "must be true or false, not " + Describe(j));
  *out = j.get<bool>();
  return std::nullopt;
}

MaybeError ReadPoint(const json& j, const std::string& pointer, Vec2* out) {
  if (!j.is_array() || j.size() != 2) {
    return Error(pointer, j.is_array() ? "a point must be [x, y], not an array of " +
                                             std::to_string(j.size()) + " numbers"
                                       : "a point must be an array [x, y], not " + Describe(j));
  }
  double x = 0, y = 0;
  if (MaybeError e = ReadNumber(j[0], Child(pointer, std::size_t{0}), &x)) return e;
  if (MaybeError e = ReadNumber(j[1], Child(pointer, std::size_t{1}), &y)) return e;
  *out = Vec2(x, y);
  return std::nullopt;
}

MaybeError ReadRing(const json& j, const std::string& pointer, Ring* out) {
  if (!j.is_array()) {
    return Error(pointer, "a ring must be an array of [x, y] points, not " + Describe(j));
  }
  Ring ring;
  ring.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    Vec2 p;
    if (MaybeError e = ReadPoint(j[i], Child(pointer, i), &p)) return e;
    ring.push_back(p);
  }
  *out = std::move(ring);
  return std::nullopt;
}

MaybeError RequireObject(const json& j, const std::string& pointer, const char* what) {
  if (!j.is_object()) {
    return Error(pointer, std::string(what) + " must be a JSON object, not " + Describe(j));
  }
  return std::nullopt;
}

MaybeError RejectUnknown(const json& j, const std::string& pointer,
                         const std::set<std::string>& known) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (known.count(it.key()) == 0) {
      return Error(Child(pointer, it.key()), "unknown member " + Quote(it.key()));
    }
  }
  return std::nullopt;
}

// Rounds to a multiple of 1/scale; dividing the integer by the scale (rather than multiplying by
// the step) gives the double nearest the decimal, so it prints short ("13.35", not
// "13.350000000000001").
double Round(double value, double scale) {
  return std::round(value * scale) / scale;
}

json PointToJson(const Vec2& p) {
  return json::array({p.x(), p.y()});
}

json RingToJson(const Ring& ring) {
  json out = json::array();
  for (const Vec2& p : ring) out.push_back(PointToJson(p));
  return out;
}

const std::map<std::string, SegmentType>& SegmentTypes() {
  static const auto* types =
      new std::map<std::string, SegmentType>{{"swath", SegmentType::kSwath},
                                             {"turn", SegmentType::kTurn},
                                             {"transit", SegmentType::kTransit},
                                             {"headland", SegmentType::kHeadland}};
  return *types;
}

// ---- robot and plan parameters (the table of api/plan_params.h) -----------------------------

// A finite number inside the descriptor's bounds: "must be positive" when the only bound is
// > 0, else kOutOfRange stating the bounds.
MaybeError ReadBoundedNumber(const PlanParamDescriptor& d, const json& j,
                             const std::string& pointer, double* out) {
  double value = 0;
  if (MaybeError e = ReadNumber(j, pointer, &value)) return e;
  const bool below = d.min && (d.min->exclusive ? value <= d.min->value : value < d.min->value);
  const bool above = d.max && (d.max->exclusive ? value >= d.max->value : value > d.max->value);
  if (below || above) {
    if (!d.max && d.min->exclusive && d.min->value == 0) return Error(pointer, "must be positive");
    std::ostringstream shown;
    shown << value;
    return Error(pointer, "must be " + PlanParamBoundsText(d) + ", not " + shown.str(),
                 StatusCode::kOutOfRange);
  }
  *out = value;
  return std::nullopt;
}

// An integer inside the descriptor's (inclusive) bounds, with ReadInteger's messages.
MaybeError ReadBoundedInteger(const PlanParamDescriptor& d, const json& j,
                              const std::string& pointer, std::int64_t* out) {
  const std::int64_t min =
      d.min ? static_cast<std::int64_t>(d.min->value) : std::numeric_limits<std::int64_t>::min();
  const std::int64_t max = d.max ? static_cast<std::int64_t>(d.max->value) : kMaxSeed;
  return ReadInteger(j, pointer, min, max, out);
}

std::set<std::string> Names(const std::vector<PlanParamDescriptor>& descriptors) {
  std::set<std::string> names;
  for (const PlanParamDescriptor& d : descriptors) names.insert(d.name);
  return names;
}

// One member of robot {...}: a number in its bounds, the kinematics, a boolean or the footprint.
MaybeError ReadRobotMember(const PlanParamDescriptor& d, const json& j, const std::string& pointer,
                           RobotParams* robot) {
  return std::visit(
      [&](auto member) -> MaybeError {
        using Member = decltype(member);
        if constexpr (std::is_same_v<Member, double RobotParams::*>) {
          return ReadBoundedNumber(d, j, pointer, &(robot->*member));
        } else if constexpr (std::is_same_v<Member, bool RobotParams::*>) {
          return ReadBool(j, pointer, &(robot->*member));
        } else if constexpr (std::is_same_v<Member, Kinematics RobotParams::*>) {
          const std::optional<Kinematics> kinematics =
              j.is_string() ? ParseKinematics(j.get<std::string>()) : std::nullopt;
          if (!kinematics) {
            return Error(pointer, "must be \"car\" or \"differential\", not " + Describe(j));
          }
          robot->*member = *kinematics;
        } else if constexpr (std::is_same_v<Member, Ring RobotParams::*>) {
          if (j.is_array() && j.size() > RobotParams::kMaxFootprintVertices) {
            return Error(pointer,
                         "has " + std::to_string(j.size()) + " vertices; the limit is " +
                             std::to_string(RobotParams::kMaxFootprintVertices),
                         StatusCode::kOutOfRange);
          }
          return ReadRing(j, pointer, &(robot->*member));
        }
        return std::nullopt;
      },
      d.target);
}

MaybeError ReadRobot(const json& j, const std::string& pointer, RobotParams* robot,
                     std::set<std::string>* set_members) {
  if (MaybeError e = RequireObject(j, pointer, "robot")) return e;
  if (MaybeError e = RejectUnknown(j, pointer, Names(RobotParamDescriptors()))) return e;
  for (const PlanParamDescriptor& d : RobotParamDescriptors()) {
    auto it = j.find(d.name);
    if (it == j.end()) continue;
    if (MaybeError e = ReadRobotMember(d, *it, Child(pointer, d.name), robot)) return e;
    set_members->insert(d.name);
  }
  return std::nullopt;
}

// What decoding the parameters needs beside the parameters: the robot members that
// robot {...} set (a shorthand must agree with them).
struct PlanParamsRead {
  PlanParams* params;
  std::set<std::string> robot_set;
};

MaybeError ReadPlanParam(const PlanParamDescriptor& d, const json& j, PlanParamsRead* read) {
  const std::string pointer = Child("", d.name);
  PlanParams& params = *read->params;
  return std::visit(
      [&](auto member) -> MaybeError {
        using Member = decltype(member);
        if constexpr (std::is_same_v<Member, double PlanParams::*>) {
          return ReadBoundedNumber(d, j, pointer, &(params.*member));
        } else if constexpr (std::is_same_v<Member, int PlanParams::*>) {
          std::int64_t value = 0;
          if (MaybeError e = ReadBoundedInteger(d, j, pointer, &value)) return e;
          params.*member = static_cast<int>(value);
        } else if constexpr (std::is_same_v<Member, std::uint64_t PlanParams::*>) {
          std::int64_t value = 0;
          if (MaybeError e = ReadBoundedInteger(d, j, pointer, &value)) return e;
          params.*member = static_cast<std::uint64_t>(value);
        } else if constexpr (std::is_same_v<Member, bool PlanParams::*>) {
          return ReadBool(j, pointer, &(params.*member));
        } else if constexpr (std::is_same_v<Member, CellOrderMethod PlanParams::*>) {
          for (CellOrderMethod order : {CellOrderMethod::kPaper, CellOrderMethod::kGa}) {
            if (j == CellOrderName(order)) {
              params.*member = order;
              return std::nullopt;
            }
          }
          return Error(pointer, "must be \"paper\" or \"ga\"");
        } else if constexpr (std::is_same_v<Member, std::optional<double> PlanParams::*>) {
          if (j.is_string()) {
            if (j != "auto") return Error(pointer, "must be a number or \"auto\"");
            params.*member = std::nullopt;
          } else if (j.is_number()) {
            double angle = 0;
            if (MaybeError e = ReadNumber(j, pointer, &angle)) return e;
            params.*member = angle;
          } else {
            return Error(pointer, "must be a number or \"auto\", not " + Describe(j));
          }
        } else if constexpr (std::is_same_v<Member, RobotParams PlanParams::*>) {
          return ReadRobot(j, pointer, &(params.*member), &read->robot_set);
        } else if constexpr (std::is_same_v<Member, double RobotParams::*>) {
          // A top-level shorthand for a robot member.
          double value = 0;
          if (MaybeError e = ReadBoundedNumber(d, j, pointer, &value)) return e;
          if (read->robot_set.count(d.robot_member) != 0 && value != params.robot.*member) {
            return Error(pointer, std::string("contradicts /robot/") + d.robot_member);
          }
          params.robot.*member = value;
        }
        return std::nullopt;
      },
      d.target);
}

// ---- segments, stats, cells ------------------------------------------------------------------

MaybeError ReadSegment(const json& j, const std::string& pointer, Segment* out) {
  if (MaybeError e = RequireObject(j, pointer, "a segment")) return e;
  if (MaybeError e = RejectUnknown(j, pointer,
                                   {"type", "kind", "start", "end", "length_m", "cell", "center",
                                    "radius_m", "sweep_rad", "reverse"})) {
    return e;
  }
  for (const char* key : {"type", "kind", "start", "end", "length_m", "cell"}) {
    if (!j.contains(key)) return Error(Child(pointer, key), "missing required member");
  }
  Segment s;
  const json& type = j["type"];
  const auto& types = SegmentTypes();
  if (!type.is_string() || types.count(type.get<std::string>()) == 0) {
    return Error(Child(pointer, "type"),
                 "must be \"swath\", \"turn\", \"transit\" or \"headland\"");
  }
  s.type = types.at(type.get<std::string>());
  const json& kind = j["kind"];
  if (!kind.is_string() || (kind != "line" && kind != "arc")) {
    return Error(Child(pointer, "kind"), "must be \"line\" or \"arc\"");
  }
  s.kind = kind == "line" ? SegmentKind::kLine : SegmentKind::kArc;
  if (MaybeError e = ReadPoint(j["start"], Child(pointer, "start"), &s.start)) return e;
  if (MaybeError e = ReadPoint(j["end"], Child(pointer, "end"), &s.end)) return e;
  if (MaybeError e = ReadNonNegative(j["length_m"], Child(pointer, "length_m"), &s.length_m)) {
    return e;
  }
  if (MaybeError e =
          ReadInt(j["cell"], Child(pointer, "cell"), 0, std::numeric_limits<int>::max(), &s.cell)) {
    return e;
  }
  if (s.kind == SegmentKind::kLine) {
    for (const char* key : {"center", "radius_m", "sweep_rad"}) {
      if (j.contains(key)) return Error(Child(pointer, key), "only arcs have this member");
    }
  } else {
    for (const char* key : {"center", "radius_m", "sweep_rad"}) {
      if (!j.contains(key)) return Error(Child(pointer, key), "missing required member of an arc");
    }
    if (MaybeError e = ReadPoint(j["center"], Child(pointer, "center"), &s.center)) return e;
    if (MaybeError e = ReadPositive(j["radius_m"], Child(pointer, "radius_m"), &s.radius_m)) {
      return e;
    }
    if (MaybeError e = ReadNumber(j["sweep_rad"], Child(pointer, "sweep_rad"), &s.sweep_rad)) {
      return e;
    }
  }
  if (auto it = j.find("reverse"); it != j.end()) {
    if (!it->is_boolean()) return Error(Child(pointer, "reverse"), "must be true or false");
    s.reverse = it->get<bool>();
  }
  // The geometry (lengths, arcs, joints) is checked by ValidateSegments once all are read.
  *out = s;
  return std::nullopt;
}

struct StatMember {
  const char* name;
  double MissionStats::*field;
};

constexpr StatMember kStatMembers[] = {
    {"path_length_m", &MissionStats::path_length_m},
    {"working_length_m", &MissionStats::working_length_m},
    {"turn_length_m", &MissionStats::turn_length_m},
    {"transit_length_m", &MissionStats::transit_length_m},
    {"coverage_ratio", &MissionStats::coverage_ratio},
    {"overlap_ratio", &MissionStats::overlap_ratio},
    {"planned_duration_s", &MissionStats::planned_duration_s},
    {"planning_ms", &MissionStats::planning_ms},
    {"non_working_paper_m", &MissionStats::non_working_paper_m},
    {"non_working_ga_m", &MissionStats::non_working_ga_m},
};

MaybeError ReadStats(const json& j, const std::string& pointer, MissionStats* out) {
  if (MaybeError e = RequireObject(j, pointer, "stats")) return e;
  std::set<std::string> known = {"turns", "cells", "min_clearance_m", "min_clearance_at",
                                 "min_clearance_segment"};
  for (const StatMember& m : kStatMembers) known.insert(m.name);
  if (MaybeError e = RejectUnknown(j, pointer, known)) return e;
  MissionStats stats;
  for (const StatMember& m : kStatMembers) {
    auto it = j.find(m.name);
    if (it == j.end()) continue;
    if (MaybeError e = ReadNonNegative(*it, Child(pointer, m.name), &(stats.*m.field))) return e;
  }
  const int max_int = std::numeric_limits<int>::max();
  if (auto it = j.find("turns"); it != j.end()) {
    if (MaybeError e = ReadInt(*it, Child(pointer, "turns"), 0, max_int, &stats.turns)) return e;
  }
  if (auto it = j.find("cells"); it != j.end()) {
    if (MaybeError e = ReadInt(*it, Child(pointer, "cells"), 0, max_int, &stats.cells)) return e;
  }
  // The body invariant's figures: absent from missions stored before they were measured.
  if (auto it = j.find("min_clearance_m"); it != j.end()) {
    if (MaybeError e = ReadNumber(*it, Child(pointer, "min_clearance_m"), &stats.min_clearance_m)) {
      return e;
    }
  }
  if (auto it = j.find("min_clearance_at"); it != j.end()) {
    if (MaybeError e =
            ReadPoint(*it, Child(pointer, "min_clearance_at"), &stats.min_clearance_at)) {
      return e;
    }
  }
  if (auto it = j.find("min_clearance_segment"); it != j.end()) {
    if (MaybeError e = ReadInt(*it, Child(pointer, "min_clearance_segment"), 0, max_int,
                               &stats.min_clearance_segment)) {
      return e;
    }
  }
  *out = stats;
  return std::nullopt;
}

MaybeError ReadCell(const json& j, const std::string& pointer, Cell* out) {
  if (MaybeError e = RequireObject(j, pointer, "a cell")) return e;
  if (MaybeError e = RejectUnknown(j, pointer, {"number", "area_m2", "neighbours", "polygon"})) {
    return e;
  }
  const int max_int = std::numeric_limits<int>::max();
  Cell cell;
  if (!j.contains("number")) return Error(Child(pointer, "number"), "missing required member");
  if (MaybeError e = ReadInt(j["number"], Child(pointer, "number"), 1, max_int, &cell.number)) {
    return e;
  }
  if (auto it = j.find("area_m2"); it != j.end()) {
    if (MaybeError e = ReadNonNegative(*it, Child(pointer, "area_m2"), &cell.area_m2)) return e;
  }
  if (auto it = j.find("neighbours"); it != j.end()) {
    const std::string p = Child(pointer, "neighbours");
    if (!it->is_array()) return Error(p, "must be an array of cell numbers");
    for (std::size_t i = 0; i < it->size(); ++i) {
      int n = 0;
      if (MaybeError e = ReadInt((*it)[i], Child(p, i), 1, max_int, &n)) return e;
      cell.neighbours.push_back(n);
    }
  }
  if (auto it = j.find("polygon"); it != j.end()) {
    const std::string p = Child(pointer, "polygon");
    if (MaybeError e = RequireObject(*it, p, "polygon")) return e;
    if (MaybeError e = RejectUnknown(*it, p, {"outer", "holes"})) return e;
    if (auto outer = it->find("outer"); outer != it->end()) {
      if (MaybeError e = ReadRing(*outer, Child(p, "outer"), &cell.polygon.outer)) return e;
    }
    if (auto holes = it->find("holes"); holes != it->end()) {
      const std::string hp = Child(p, "holes");
      if (!holes->is_array()) return Error(hp, "must be an array of rings");
      for (std::size_t i = 0; i < holes->size(); ++i) {
        Ring ring;
        if (MaybeError e = ReadRing((*holes)[i], Child(hp, i), &ring)) return e;
        cell.polygon.holes.push_back(std::move(ring));
      }
    }
  }
  *out = std::move(cell);
  return std::nullopt;
}

// Stats a mission file did not carry: lengths by type, turns (runs of consecutive turn
// segments), cells, planned duration (from the sampled path, or sampling a window at a time when
// it was not kept).
MissionStats ComputeStats(const Mission& mission) {
  MissionStats stats = SummarizeSegments(mission.segments);
  if (!mission.cells.empty()) {
    stats.cells = static_cast<int>(mission.cells.size());
  } else {
    std::set<int> cells;
    for (const Segment& s : mission.segments) {
      if (s.cell > 0) cells.insert(s.cell);
    }
    stats.cells = static_cast<int>(cells.size());
  }
  const PlanParams& params = mission.params;
  stats.planned_duration_s =
      mission.path.empty() ? PathDuration(mission.segments, params.robot, params.sample_step_m)
                           : PathDuration(mission.path);
  return stats;
}

json ErrorStatsToJson(const ErrorStats& s) {
  return {{"rms", s.rms}, {"p95", s.p95}, {"max", s.max}, {"samples", s.count}};
}

}  // namespace

// ---- public ------------------------------------------------------------------------------------

ApiResult<std::string> NameFromJson(const json& value, const std::string& pointer,
                                    const NameRule& rule) {
  if (!value.is_string()) return Error(pointer, "must be a string, not " + Describe(value));
  const std::string& name = value.get_ref<const std::string&>();
  std::size_t chars = 0;  // code points: bytes that do not continue a UTF-8 sequence
  for (std::size_t i = 0; i < name.size(); ++i) {
    const auto byte = static_cast<unsigned char>(name[i]);
    if ((byte & 0xC0) == 0x80) continue;
    ++chars;
    if (rule.control_characters_allowed) continue;
    // C0 and DEL are single bytes; C1 (U+0080-U+009F) is 0xC2 0x80-0x9F.
    unsigned code = byte;
    if (byte == 0xC2 && i + 1 < name.size()) code = static_cast<unsigned char>(name[i + 1]);
    if (byte < 0x20 || byte == 0x7F || (byte == 0xC2 && code >= 0x80 && code <= 0x9F)) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "U+%04X", code);
      return Error(pointer, std::string("must not hold control characters: ") + hex +
                                " is character " + std::to_string(chars));
    }
  }
  if (chars < rule.min_chars) {
    return Error(pointer, rule.min_chars == 1 ? std::string("must not be empty")
                                              : "must have at least " +
                                                    std::to_string(rule.min_chars) + " characters");
  }
  if (chars > rule.max_chars) {
    return Error(pointer, "is longer than " + std::to_string(rule.max_chars) + " characters",
                 StatusCode::kOutOfRange);
  }
  return name;
}

std::string ApiError::ToString() const {
  return pointer.empty() ? detail : pointer + ": " + detail;
}

std::string EscapePointerToken(std::string_view token) {
  std::string out;
  out.reserve(token.size());
  for (char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

// Follows the parse (as its callback) to know the JSON pointer of the value being read, which
// names a number that overflows a double when the parser gives up, and the keys each open object
// has had so far, which names the first member that repeats a key.
namespace {
class ParseTracker {
 public:
  bool Event(json::parse_event_t event, const json& parsed) {
    using Event = json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        stack_.push_back({event == Event::array_start, 0, "", {}});
        break;
      case Event::key: {
        Frame& frame = stack_.back();
        frame.key = parsed.get_ref<const std::string&>();
        if (!frame.keys.insert(frame.key).second && !duplicate_) {
          duplicate_ = Error(Pointer(), "duplicate key " + Quote(frame.key) +
                                            ": a key may appear once in an object");
        }
        break;
      }
      case Event::object_end:
      case Event::array_end:
        stack_.pop_back();
        NextValue();
        break;
      case Event::value:
        NextValue();
        break;
    }
    return true;  // keep every value
  }

  // The pointer of the value being read.
  std::string Pointer() const {
    std::string pointer;
    for (const Frame& frame : stack_) {
      pointer += "/" + (frame.array ? std::to_string(frame.index) : EscapePointerToken(frame.key));
    }
    return pointer;
  }
  // The error naming the first member whose key its object already had.
  const MaybeError& duplicate() const { return duplicate_; }

 private:
  struct Frame {
    bool array = false;
    std::size_t index = 0;  // arrays: the index of the next value
    std::string key;        // objects: the key of the member being read
    std::set<std::string> keys;
  };
  void NextValue() {
    if (!stack_.empty() && stack_.back().array) ++stack_.back().index;
  }
  std::vector<Frame> stack_;
  MaybeError duplicate_;
};
}  // namespace

ApiResult<json> ParseJson(std::string_view text) {
  ParseTracker tracker;
  try {
    json parsed = json::parse(text.begin(), text.end(),
                              [&tracker](int, json::parse_event_t event, json& value) {
                                return tracker.Event(event, value);
                              });
    // Parsers differ on which copy wins; taking either would guess at the writer's intent.
    if (const MaybeError& duplicate = tracker.duplicate()) return *duplicate;
    return parsed;
  } catch (const json::exception& e) {
    std::string what = e.what();
    // Drop nlohmann's "[json.exception.parse_error.101] " prefix.
    if (auto close = what.find("] "); what.rfind("[json.exception", 0) == 0 && close != what.npos) {
      what = what.substr(close + 2);
    }
    what = AsciiOnly(OneLine(what));
    if (dynamic_cast<const json::out_of_range*>(&e) != nullptr) {  // a number overflowed
      return ApiError{StatusCode::kOutOfRange, tracker.Pointer(),
                      "not a finite number (" + what + ")"};
    }
    return Error("", "invalid JSON: " + what);
  } catch (const std::exception& e) {
    return Error("", "invalid JSON: " + OneLine(e.what()));
  }
}

bool IsJsonSyntaxError(const ApiError& error) {
  return error.code == StatusCode::kInvalidArgument && error.pointer.empty();
}

std::string LocationPointer(const ErrorLocation& where) {
  using Part = ErrorLocation::Part;
  switch (where.part) {
    case Part::kBoundary:
      return "/boundary";
    case Part::kObstacles:
      return "/obstacles";
    case Part::kObstacle:
      return Child("/obstacles", static_cast<std::size_t>(where.index));
    case Part::kSegment: {
      const std::string segment = Child("/segments", static_cast<std::size_t>(where.index));
      return where.name.empty() ? segment : Child(segment, where.name);
    }
    case Part::kParameter: {
      std::string pointer;  // "robot.clearance_m" -> /robot/clearance_m
      for (std::size_t from = 0; from <= where.name.size();) {
        const std::size_t dot = std::min(where.name.find('.', from), where.name.size());
        pointer = Child(pointer, std::string_view(where.name).substr(from, dot - from));
        from = dot + 1;
      }
      return pointer;
    }
  }
  return "";
}

ApiError FieldErrorFromStatus(const Status& status) {
  const StatusCode code = status.code() == StatusCode::kOk ? StatusCode::kInternal : status.code();
  const ErrorLocation* where = status.location();
  if (where == nullptr) return ApiError{code, "", OneLine(status.message())};
  std::string pointer = LocationPointer(*where);
  if (where->vertex >= 0) pointer = Child(pointer, static_cast<std::size_t>(where->vertex));
  return ApiError{code, pointer, OneLine(where->detail)};
}

// ValidateSegments' located failure -> /segments/K/member; the path's size -> /segments.
ApiError SegmentsError(const Status& status) {
  const ErrorLocation* where = status.location();
  if (where == nullptr) return ApiError{status.code(), "/segments", OneLine(status.message())};
  return ApiError{status.code(), LocationPointer(*where), OneLine(where->detail)};
}

static ApiResult<Field> FieldFromJsonUncheckedImpl(const json& j) {
  if (MaybeError e = RequireObject(j, "", "a field")) return *e;
  if (MaybeError e = RejectUnknown(j, "", {"name", "boundary", "obstacles"})) return *e;
  Field field;
  if (auto it = j.find("name"); it != j.end()) {
    ApiResult<std::string> name = NameFromJson(*it, "/name", kFieldNameRule);
    if (!name.ok()) return name.error();
    field.name = *name;
  }
  auto boundary = j.find("boundary");
  if (boundary == j.end()) return Error("/boundary", "missing required member");
  if (MaybeError e = ReadRing(*boundary, "/boundary", &field.boundary)) return *e;
  if (auto it = j.find("obstacles"); it != j.end()) {
    if (!it->is_array()) {
      return Error("/obstacles", "must be an array of rings, not " + Describe(*it));
    }
    for (std::size_t i = 0; i < it->size(); ++i) {
      Ring ring;
      if (MaybeError e = ReadRing((*it)[i], Child("/obstacles", i), &ring)) return *e;
      field.obstacles.push_back(std::move(ring));
    }
  }
  return field;
}

ApiResult<Field> FieldFromJson(const json& j, const FieldLimits& limits) {
  ApiResult<Field> field = FieldFromJsonUnchecked(j);
  if (!field.ok()) return field;
  return GuardExceptions("internal error while decoding", [&]() -> ApiResult<Field> {
    StatusOr<ValidField> valid = ValidateField(*field, limits);
    if (!valid.ok()) return FieldErrorFromStatus(valid.status());
    return field;
  });
}

json FieldToJson(const Field& field) {
  json out = json::object();
  out["name"] = field.name;
  out["boundary"] = RingToJson(field.boundary);
  json obstacles = json::array();
  for (const Ring& ring : field.obstacles) obstacles.push_back(RingToJson(ring));
  out["obstacles"] = std::move(obstacles);
  return out;
}

static ApiResult<PlanParams> PlanParamsFromJsonImpl(const json& j, const PlanParams& defaults) {
  if (MaybeError e = RequireObject(j, "", "plan parameters")) return *e;
  if (MaybeError e = RejectUnknown(j, "", Names(PlanParamDescriptors()))) return *e;
  PlanParams params = defaults;
  PlanParamsRead read{&params, {}};
  for (const PlanParamDescriptor& d : PlanParamDescriptors()) {
    auto it = j.find(d.name);
    if (it == j.end()) continue;
    if (MaybeError e = ReadPlanParam(d, *it, &read)) return *e;
  }
  // The robot's own rules, over the members given and the defaults: point at the member, or at
  // the shorthand that set it.
  if (RobotParams::Issue issue = params.robot.Check(); !issue.status.ok()) {
    std::string pointer = Child("/robot", issue.member);
    for (const PlanParamDescriptor& d : PlanParamDescriptors()) {
      if (d.robot_member != nullptr && std::string(d.robot_member) == issue.member &&
          read.robot_set.count(issue.member) == 0 && j.contains(d.name)) {
        pointer = Child("", d.name);
      }
    }
    return ApiError{issue.status.code(), pointer, OneLine(issue.status.message())};
  }
  return params;
}

json PlanParamsToJson(const PlanParams& params) {
  json out = json::object();
  for (const PlanParamDescriptor& d : PlanParamDescriptors()) {
    out[d.name] = PlanParamValue(d, params);
  }
  return out;
}

json SegmentToJson(const Segment& s) {
  json out = json::object();
  out["type"] = SegmentTypeName(s.type);
  out["kind"] = SegmentKindName(s.kind);
  out["start"] = PointToJson(s.start);
  out["end"] = PointToJson(s.end);
  out["length_m"] = s.length_m;
  out["cell"] = s.cell;
  if (s.kind == SegmentKind::kArc) {
    out["center"] = PointToJson(s.center);
    out["radius_m"] = s.radius_m;
    out["sweep_rad"] = s.sweep_rad;
  }
  if (s.reverse) out["reverse"] = true;
  return out;
}

json StatsToJson(const MissionStats& stats) {
  json out = json::object();
  for (const StatMember& m : kStatMembers) out[m.name] = stats.*m.field;
  out["turns"] = stats.turns;
  out["cells"] = stats.cells;
  out["min_clearance_m"] = stats.min_clearance_m;
  out["min_clearance_at"] = json::array({stats.min_clearance_at.x(), stats.min_clearance_at.y()});
  out["min_clearance_segment"] = stats.min_clearance_segment;
  return out;
}

json CellToJson(const Cell& cell) {
  json holes = json::array();
  for (const Ring& ring : cell.polygon.holes) holes.push_back(RingToJson(ring));
  json out = json::object();
  out["number"] = cell.number;
  out["area_m2"] = cell.area_m2;
  out["neighbours"] = cell.neighbours;
  out["polygon"] = {{"outer", RingToJson(cell.polygon.outer)}, {"holes", std::move(holes)}};
  return out;
}

json PathPointsToJson(const std::vector<PathSample>& path, std::size_t begin, std::size_t end) {
  json points = json::array();
  for (std::size_t i = begin; i < end; ++i) {
    points.push_back(json::array({Round(path[i].position.x(), kPathScalePerM),
                                  Round(path[i].position.y(), kPathScalePerM)}));
  }
  return points;
}

json PathSpeedsToJson(const std::vector<PathSample>& path, std::size_t begin, std::size_t end) {
  json speeds = json::array();
  for (std::size_t i = begin; i < end; ++i)
    speeds.push_back(Round(path[i].speed_mps, kSpeedScalePerMps));
  return speeds;
}

json MissionToJson(const Mission& mission, const MissionJsonOptions& options) {
  json out = json::object();
  out["field_name"] = mission.field_name;
  out["params"] = PlanParamsToJson(mission.params);
  json segments = json::array();
  for (const Segment& s : mission.segments) segments.push_back(SegmentToJson(s));
  out["segments"] = std::move(segments);
  if (options.include_path) {
    out["path"] = PathPointsToJson(mission.path, 0, mission.path.size());
    out["speeds_mps"] = PathSpeedsToJson(mission.path, 0, mission.path.size());
  }
  out["stats"] = StatsToJson(mission.stats);
  json cells = json::array();
  for (const Cell& c : mission.cells) cells.push_back(CellToJson(c));
  out["cells"] = std::move(cells);
  out["order"] = mission.order;
  if (options.field != nullptr) out["field"] = FieldToJson(*options.field);
  return out;
}

json RunMetricsToJson(const RunMetrics& m) {
  return {
      {"outcome", RunOutcomeName(m.outcome)},
      {"planned_length_m", m.planned_length_m},
      {"tracked_length_m", m.tracked_length_m},
      {"run_time_s", m.run_time_s},
      {"lateral_m", ErrorStatsToJson(m.lateral)},
      {"lateral_straights_m", ErrorStatsToJson(m.lateral_straights)},
      {"lateral_turns_m", ErrorStatsToJson(m.lateral_turns)},
      {"heading_rad", ErrorStatsToJson(m.heading)},
      {"heading_straights_rad", ErrorStatsToJson(m.heading_straights)},
      {"heading_turns_rad", ErrorStatsToJson(m.heading_turns)},
      {"actuator_saturation_share", m.actuator_saturation_share},
      {"law_saturation_share", m.law_saturation_share},
      {"settling_mean_m", m.mean_settling_m},
      {"settling_max_m", m.max_settling_m},
      {"turns_left", m.settling_distances_m.size()},
  };
}

json BodyClearanceToJson(const BodyClearance& c) {
  if (!std::isfinite(c.min_clearance_m)) return nullptr;
  return {{"min_clearance_m", c.min_clearance_m},
          {"t_s", c.t_s},
          {"at", json::array({c.where.x(), c.where.y()})},
          {"incursion", c.min_clearance_m < 0},
          {"area_outside_m2", c.area_outside_m2}};
}

static ApiResult<Mission> MissionFromJsonImpl(const json& j, const MissionDecodeOptions& options) {
  if (MaybeError e = RequireObject(j, "", "a mission")) return *e;
  Mission mission;
  if (auto it = j.find("field_name"); it != j.end()) {
    ApiResult<std::string> name = NameFromJson(*it, "/field_name", kFieldNameRule);
    if (!name.ok()) return name.error();
    mission.field_name = *name;
  }
  auto params_it = j.find("params");
  if (params_it == j.end()) return Error("/params", "missing required member");
  {
    ApiResult<PlanParams> params = PlanParamsFromJson(*params_it);
    if (!params.ok()) {
      ApiError e = params.error();
      e.pointer = "/params" + e.pointer;
      return e;
    }
    mission.params = *params;
  }
  if (!mission.params.sweep_angle_deg) {
    return Error("/params/sweep_angle_deg", "a mission records the angle used, not \"auto\"");
  }
  auto segments_it = j.find("segments");
  if (segments_it == j.end()) return Error("/segments", "missing required member");
  if (!segments_it->is_array()) {
    return Error("/segments", "must be an array of segments, not " + Describe(*segments_it));
  }
  if (segments_it->empty()) return Error("/segments", "must not be empty");
  for (std::size_t i = 0; i < segments_it->size(); ++i) {
    const std::string pointer = Child("/segments", i);
    Segment s;
    if (MaybeError e = ReadSegment((*segments_it)[i], pointer, &s)) return *e;
    mission.segments.push_back(s);
  }
  if (auto it = j.find("cells"); it != j.end()) {
    if (!it->is_array()) return Error("/cells", "must be an array of cells");
    std::set<int> numbers;
    for (std::size_t i = 0; i < it->size(); ++i) {
      Cell cell;
      if (MaybeError e = ReadCell((*it)[i], Child("/cells", i), &cell)) return *e;
      if (!numbers.insert(cell.number).second) {
        return Error(Child(Child("/cells", i), "number"), "repeats an earlier cell's number");
      }
      mission.cells.push_back(std::move(cell));
    }
  }
  if (auto it = j.find("order"); it != j.end()) {
    if (!it->is_array()) return Error("/order", "must be an array of cell numbers");
    std::set<int> numbers;
    for (const Cell& c : mission.cells) numbers.insert(c.number);
    for (std::size_t i = 0; i < it->size(); ++i) {
      int n = 0;
      if (MaybeError e =
              ReadInt((*it)[i], Child("/order", i), 1, std::numeric_limits<int>::max(), &n)) {
        return *e;
      }
      if (!mission.cells.empty() && numbers.count(n) == 0) {
        return Error(Child("/order", i), "names no cell of /cells");
      }
      mission.order.push_back(n);
    }
  }
  // The path is rebuilt in memory: a document must not ask for more than a plan may make.
  if (Status st = ValidateSegments(mission.segments, mission.params.sample_step_m,
                                   PlanLimits().max_path_samples);
      !st.ok()) {
    return SegmentsError(st);
  }
  if (Status st = ValidateReverse(mission.segments, mission.params.robot); !st.ok()) {
    return SegmentsError(st);
  }
  auto stats_it = j.find("stats");
  if (options.sample_path) {
    try {
      mission.path =
          SamplePath(mission.segments, mission.params.robot, mission.params.sample_step_m);
    } catch (const std::exception& e) {
      return Error("/segments", std::string("cannot sample the path: ") + OneLine(e.what()),
                   StatusCode::kInternal);
    }
  }
  if (stats_it != j.end()) {
    if (MaybeError e = ReadStats(*stats_it, "/stats", &mission.stats)) return *e;
  } else {
    mission.stats = ComputeStats(mission);
  }
  return mission;
}

ApiResult<Field> FieldFromJsonUnchecked(const json& j) {
  return GuardExceptions("internal error while decoding",
                         [&] { return FieldFromJsonUncheckedImpl(j); });
}

ApiResult<PlanParams> PlanParamsFromJson(const json& j, const PlanParams& defaults) {
  return GuardExceptions("internal error while decoding",
                         [&] { return PlanParamsFromJsonImpl(j, defaults); });
}

ApiResult<Mission> MissionFromJson(const json& j, const MissionDecodeOptions& options) {
  return GuardExceptions("internal error while decoding",
                         [&] { return MissionFromJsonImpl(j, options); });
}

}  // namespace furrow::api
