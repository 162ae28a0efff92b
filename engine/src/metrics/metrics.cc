#include "engine/metrics.h"

#include <algorithm>
#include <cmath>

namespace furrow {

ErrorStats SummarizeErrors(std::vector<double>& values) {
  ErrorStats s;
  s.count = static_cast<int>(values.size());
  if (values.empty()) return s;
  double sum2 = 0;
  for (double& v : values) {
    v = std::abs(v);
    sum2 += v * v;
    s.max = std::max(s.max, v);
  }
  s.rms = std::sqrt(sum2 / values.size());
  const size_t rank = static_cast<size_t>(std::ceil(0.95 * values.size())) - 1;
  std::nth_element(values.begin(), values.begin() + rank, values.end());
  s.p95 = values[rank];
  return s;
}

RunMetrics ComputeMetrics(const Mission& mission, const SimulationResult& run,
                          double settle_band_m) {
  RunMetrics m;
  m.outcome = run.outcome;
  m.planned_length_m = mission.path.empty() ? 0 : mission.path.back().s_m;
  m.tracked_length_m = run.tracked_length_m;
  m.run_time_s = run.run_time_s;

  const size_t n = run.samples.size();
  std::vector<double> lat, lat_straight, lat_turn, head, head_straight, head_turn;
  lat.reserve(n);
  head.reserve(n);
  int actuator_saturated = 0, law_saturated = 0;
  bool previous_turn = false;
  bool settling = false;
  int settle_segment = 0;
  double exit_odometer = 0, last_violation = 0;
  auto close_settling = [&]() {
    if (!settling) return;
    m.settling_distances_m.push_back(last_violation - exit_odometer);
    settling = false;
  };
  for (const SimSample& s : run.samples) {
    const bool turn = IsTurn(mission.segments[s.segment].type);
    lat.push_back(s.lateral_error_m);
    (turn ? lat_turn : lat_straight).push_back(s.lateral_error_m);
    if (!s.pivoting) {
      head.push_back(s.heading_error_rad);
      (turn ? head_turn : head_straight).push_back(s.heading_error_rad);
    }
    actuator_saturated += s.actuator_saturated;
    law_saturated += s.law_saturated;

    if (settling && s.segment != settle_segment) close_settling();
    if (!turn && previous_turn) {
      settling = true;
      settle_segment = s.segment;
      exit_odometer = last_violation = s.odometer_m;
    }
    if (settling && std::abs(s.lateral_error_m) >= settle_band_m) last_violation = s.odometer_m;
    previous_turn = turn;
  }
  close_settling();

  m.lateral = SummarizeErrors(lat);
  m.lateral_straights = SummarizeErrors(lat_straight);
  m.lateral_turns = SummarizeErrors(lat_turn);
  m.heading = SummarizeErrors(head);
  m.heading_straights = SummarizeErrors(head_straight);
  m.heading_turns = SummarizeErrors(head_turn);
  if (n > 0) {
    m.actuator_saturation_share = static_cast<double>(actuator_saturated) / n;
    m.law_saturation_share = static_cast<double>(law_saturated) / n;
  }
  for (double d : m.settling_distances_m) {
    m.mean_settling_m += d / m.settling_distances_m.size();
    m.max_settling_m = std::max(m.max_settling_m, d);
  }
  return m;
}

}  // namespace furrow
