// Skip-row patterns (engine/src/swaths.h): when the rows are closer than twice the minimum
// turning radius, rows worked k apart and joined by semicircles, offered next to the bulb-turn
// fold-back; on the farm field with a 3 m drill that turns on 3 m.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <set>

#include "engine/coverage.h"
#include "engine/decomposition.h"
#include "engine/field.h"
#include "engine/field_generators.h"
#include "engine/planner.h"
#include "engine/src/clearance.h"
#include "engine/src/swaths.h"
#include "engine/src/turns.h"
#include "engine/transit.h"
#include "engine/workable_coverage.h"

namespace furrow {
namespace {

TEST(SkipRowOrderTest, EveryRowOnceAndEveryJumpAtLeastK) {
  for (size_t jump = 2; jump <= 6; ++jump) {
    for (size_t rows = 2 * jump; rows <= 90; ++rows) {
      SCOPED_TRACE(::testing::Message() << "jump " << jump << ", rows " << rows);
      const std::vector<size_t> order = SkipRowOrder(rows, jump);
      ASSERT_EQ(order.size(), rows);
      EXPECT_EQ(std::set<size_t>(order.begin(), order.end()).size(), rows);
      EXPECT_LT(*std::max_element(order.begin(), order.end()), rows);
      for (size_t j = 1; j < rows; ++j) {
        const size_t d =
            order[j] > order[j - 1] ? order[j] - order[j - 1] : order[j - 1] - order[j];
        EXPECT_GE(d, jump);
        EXPECT_LE(d, 3 * jump);
      }
      // It starts in the first block and ends in the last (at most 4k - 1 rows).
      EXPECT_LT(order.front(), 2 * jump);
      EXPECT_GE(order.back() + 4 * jump, rows);
    }
  }
}

TEST(SkipRowOrderTest, NoneWithoutAJumpOrWithTooFewRows) {
  EXPECT_TRUE(SkipRowOrder(20, 1).empty());
  EXPECT_TRUE(SkipRowOrder(3, 2).empty());  // the middle row is next to both others
  EXPECT_TRUE(SkipRowOrder(5, 3).empty());
  EXPECT_EQ(SkipRowOrder(4, 2), (std::vector<size_t>{1, 3, 0, 2}));
  EXPECT_EQ(SkipRowOrder(5, 2), (std::vector<size_t>{0, 3, 1, 4, 2}));
  EXPECT_EQ(SkipRowOrder(8, 2), (std::vector<size_t>{1, 3, 0, 2, 5, 7, 4, 6}));
}

TEST(ArcTurnPlannerTest, TheRowJumpIsTheFewestRowsForASemicircle) {
  const ArcTurnPlanner turns(3);
  EXPECT_EQ(turns.RowJump(6), 1);
  EXPECT_EQ(turns.RowJump(3), 2);
  EXPECT_EQ(turns.RowJump(2.9), 3);
  EXPECT_EQ(turns.RowJump(1), 6);
  EXPECT_EQ(ArcTurnPlanner(1e9).RowJump(0.1), 1000000);  // capped, no overflow
}

// The farm field's cells with the drill: each cell's patterns, built as the planner builds them.
struct FarmCells {
  PlanParams params = testing::DrillParams();
  ValidField valid;
  Decomposition dec;
  std::vector<std::vector<CellPattern>> patterns;

  explicit FarmCells(double min_turn_radius_m) {
    params.robot.min_turn_radius_m = min_turn_radius_m;
    valid = *ValidateField(testing::FarmField());
    dec = Decompose(valid, BestSweepAngle(valid));
    const double half_width = std::max(params.robot.width_m, params.swath_width_m) / 2;
    const Clearance clearance(dec.free_space_sweep);
    const TransitPlanner transit =
        *TransitPlanner::Create(dec.free_space_sweep, half_width - kTangencySlackM, 0.25e-3);
    const ArcTurnPlanner turns(min_turn_radius_m);
    const CellPlanner planner(clearance, transit, turns, params);
    for (const SweepCell& cell : dec.cells) {
      StatusOr<std::vector<CellPattern>> p = planner.Patterns(cell, planner.RowsOf(cell));
      EXPECT_TRUE(p.ok()) << p.status().ToString();
      patterns.push_back(p.ok() ? *p : std::vector<CellPattern>{});
    }
  }

  // Each cell's cheapest pattern of the kind (the bulb fold-back where a cell has no skip-row
  // pattern).
  std::vector<const CellPattern*> Cheapest(bool skip_rows) const {
    std::vector<const CellPattern*> out;
    for (const auto& cell : patterns) {
      const CellPattern* best = nullptr;
      for (const CellPattern& p : cell) {
        if (p.skip_rows != skip_rows) continue;
        if (!best || p.inner_non_working_m < best->inner_non_working_m) best = &p;
      }
      if (!best && !cell.empty()) best = &cell.front();
      if (best) out.push_back(best);
    }
    return out;
  }

  // The seeded share of the free area and the share of the seeded ground seeded twice, over
  // Cheapest(skip_rows): the tool is down on swaths and headland passes only.
  CoverageReport Seeded(bool skip_rows) const {
    std::vector<Segment> seeded;
    for (const CellPattern* p : Cheapest(skip_rows)) {
      for (const Segment& s : p->segments) {
        if (IsToolDown(s.type)) seeded.push_back(s);
      }
    }
    return MeasureCoverage(dec.free_space_sweep, seeded, params.swath_width_m / 2);
  }

  // The length of the turns of Cheapest(skip_rows), metres.
  double TurnLength(bool skip_rows) const {
    double length = 0;
    for (const CellPattern* p : Cheapest(skip_rows)) {
      for (const Segment& s : p->segments) length += s.type == SegmentType::kTurn ? s.length_m : 0;
    }
    return length;
  }
};

// The turns of a segment list: runs of consecutive turn pieces, as (start, end) of each run.
std::vector<std::pair<Vec2, Vec2>> TurnEnds(const std::vector<Segment>& segments) {
  std::vector<std::pair<Vec2, Vec2>> turns;
  for (size_t i = 0; i < segments.size(); ++i) {
    if (segments[i].type != SegmentType::kTurn) continue;
    if (i == 0 || segments[i - 1].type != SegmentType::kTurn) {
      turns.emplace_back(segments[i].start, segments[i].end);
    }
    turns.back().second = segments[i].end;
  }
  return turns;
}

TEST(SkipRowsTest, FarmFieldDrillSkipRowPatternsTurnWithoutLoopsAndCoverAsFully) {
  const double radius_m = 3;  // spacing just under 3 m < 2 x 3 m: rows three apart
  const FarmCells farm(radius_m);
  int skip_patterns = 0;
  for (const auto& cell : farm.patterns) {
    for (const CellPattern& p : cell) {
      if (!p.skip_rows) continue;
      ++skip_patterns;
      // Every turn joins rows at least 2 x radius apart on one semicircle of at least the radius
      // (and straights along its rows): no loop, no bulb.
      for (const auto& [from, to] : TurnEnds(p.segments)) {
        EXPECT_GE((to - from).norm(), 2 * radius_m - 1e-9);
      }
      double turned = 0;
      for (const Segment& s : p.segments) {
        if (s.type != SegmentType::kTurn) {
          EXPECT_EQ(turned, 0);
          turned = 0;
          continue;
        }
        if (s.kind == SegmentKind::kArc) {
          EXPECT_GE(s.radius_m, radius_m - 1e-9);
          turned += std::abs(s.sweep_rad);
          if (std::abs(turned - M_PI) < 1e-9) turned = 0;
        }
      }
    }
  }
  EXPECT_GT(skip_patterns, 0);
  // The field seeded as fully as by the bulb fold-back; the turns' lengths and the shares seeded
  // twice are reported (the headlands follow either kind's turns; the route picks per cell).
  const CoverageReport bulb = farm.Seeded(false), skip = farm.Seeded(true);
  std::cout << "farm field, 3 m drill, 3 m radius, each cell's cheapest pattern: bulb fold-back "
            << farm.TurnLength(false) << " m of turns, seeds " << 100 * bulb.coverage_ratio
            << " % of the free area, " << 100 * bulb.overlap_ratio << " % of it twice; skip-row "
            << farm.TurnLength(true) << " m, " << 100 * skip.coverage_ratio << " %, "
            << 100 * skip.overlap_ratio << " % twice\n";
  ::testing::Test::RecordProperty("skip_row_seeded_twice_percent",
                                  std::to_string(100 * skip.overlap_ratio));
  EXPECT_GE(skip.coverage_ratio, bulb.coverage_ratio - 0.005);
}

TEST(SkipRowsTest, FarmFieldDrillPlanReportsCoverageAndSeededTwice) {
  PlanParams params = testing::DrillParams();
  params.robot.min_turn_radius_m = 3;
  const Field field = testing::FarmField();
  StatusOr<Mission> m = Plan(field, params);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  std::vector<Segment> seeded;
  for (const Segment& s : m->segments) {
    if (IsToolDown(s.type)) seeded.push_back(s);
  }
  int skip_turns = 0;  // turns between rows more than one spacing apart
  for (const auto& [from, to] : TurnEnds(m->segments)) {
    skip_turns += (to - from).norm() > 1.5 * params.swath_width_m;
  }
  const CoverageReport report =
      MeasureCoverage(ValidateField(field)->free_space, seeded, params.swath_width_m / 2);
  const double workable = testing::WorkableCoverage(field, *m);
  std::cout << "farm field plan, 3 m drill, 3 m radius: coverage " << 100 * m->stats.coverage_ratio
            << " % (" << 100 * workable << " % of the workable area), seeded "
            << 100 * report.coverage_ratio << " %, seeded twice " << 100 * report.overlap_ratio
            << " % (target 5 %), overlap with the turns " << 100 * m->stats.overlap_ratio << " %, "
            << m->stats.turns << " turns, " << skip_turns << " skip-row turns\n";
  EXPECT_GT(skip_turns, 0);  // the planner chose skip-row patterns
  // Of the workable area: the band along the walls that the tool cannot reach with the body and
  // its margin inside (WorkableArea()) is no part of what a pattern can cover.
  EXPECT_GE(workable, 0.995);
  // With the headland passes sized by the turns' reach alone and the rows running into them,
  // 17.5 % was seeded twice; with the row ends placed by the body's clearance instead of the
  // tool's corners, 7.7 %; the target is 5 %.
  EXPECT_LT(report.overlap_ratio, 0.06);
}

}  // namespace
}  // namespace furrow
