#include <gtest/gtest.h>

#include "api/codec.h"

namespace furrow::api {
namespace {

TEST(RunMetricsToJson, NamesCarryUnitsAndStatisticsAreComplete) {
  RunMetrics m;
  m.outcome = RunOutcome::kIncomplete;
  m.planned_length_m = 100;
  m.tracked_length_m = 50.5;
  m.run_time_s = 80;
  m.lateral = {0.02, 0.04, 0.08, 400};
  m.heading_turns = {0.1, 0.2, 0.3, 40};
  m.settling_distances_m = {0.5, 1.5};
  m.mean_settling_m = 1;
  m.max_settling_m = 1.5;
  const nlohmann::json j = RunMetricsToJson(m);
  EXPECT_EQ(j["outcome"], "incomplete");
  EXPECT_EQ(j["planned_length_m"], 100);
  EXPECT_EQ(j["tracked_length_m"], 50.5);
  EXPECT_EQ(j["run_time_s"], 80);
  EXPECT_EQ(j["lateral_m"],
            nlohmann::json({{"rms", 0.02}, {"p95", 0.04}, {"max", 0.08}, {"samples", 400}}));
  EXPECT_EQ(j["heading_turns_rad"]["p95"], 0.2);
  for (const char* key :
       {"lateral_straights_m", "lateral_turns_m", "heading_rad", "heading_straights_rad",
        "actuator_saturation_share", "law_saturation_share"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["settling_mean_m"], 1);
  EXPECT_EQ(j["settling_max_m"], 1.5);
  EXPECT_EQ(j["turns_left"], 2);
}

}  // namespace
}  // namespace furrow::api
