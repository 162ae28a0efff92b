#include <gtest/gtest.h>

#include <array>

#include "engine/control.h"

namespace furrow {
namespace {

constexpr double kPeriod_s = 0.02;

TEST(PidIncrementTest, PaperGainsGiveTheTextbookVector) {
  const IncrementCoefficients c = PidIncrement(PidGains{}, kPeriod_s);
  EXPECT_DOUBLE_EQ(c.c0, 20);
  EXPECT_DOUBLE_EQ(c.c1, -15);
  EXPECT_DOUBLE_EQ(c.c2, 5);
}

TEST(PidIncrementTest, ContinuousGainsConvertToOtherPeriods) {
  // 100 Hz: kp (1 + T/ti + td/T) = 5 (1 + 1 + 2), -kp (1 + 2 td/T) = -25, kp td/T = 10.
  const IncrementCoefficients c = PidIncrement(PidGains{}, 0.01);
  EXPECT_DOUBLE_EQ(c.c0, 20);
  EXPECT_DOUBLE_EQ(c.c1, -25);
  EXPECT_DOUBLE_EQ(c.c2, 10);
}

TEST(IncrementalPidTest, AppliesTheIncrementToTheHistory) {
  IncrementalPid pid(PidGains{}, kPeriod_s);
  pid.Reset(0, 0);
  EXPECT_NEAR(pid.Update(0.01), 20 * 0.01, 1e-12);
  EXPECT_NEAR(pid.Update(0.02), 0.2 + 20 * 0.02 - 15 * 0.01, 1e-12);
  EXPECT_NEAR(pid.Update(0.015), 0.45 + 20 * 0.015 - 15 * 0.02 + 5 * 0.01, 1e-12);
}

TEST(IncrementalPidTest, BumplessStartAddsOnlyTheIntegralStep) {
  IncrementalPid pid(PidGains{}, kPeriod_s);
  pid.Reset(0.3, 0.01);
  // e(k) = e(k-1) = e(k-2): only kp T/ti e = 10 e remains.
  EXPECT_NEAR(pid.Update(0.01), 0.3 + 10 * 0.01, 1e-12);
}

TEST(IncrementalPidTest, AntiWindupHoldsUInRangeAndLeavesTheRailAtOnce) {
  IncrementalPid pid(PidGains{}, kPeriod_s);
  pid.Reset(0, 0);
  for (int i = 0; i < 500; ++i) {
    const double u = pid.Update(1.0);
    ASSERT_GE(u, -1);
    ASSERT_LE(u, 1);
  }
  EXPECT_DOUBLE_EQ(pid.Update(1.0), 1.0);
  // A small reversed error moves u off the rail on the very next sample: nothing wound up.
  EXPECT_LT(pid.Update(-0.01), 1.0);
}

struct CasePattern {
  std::array<double, 3> errors;  // e(k-2), e(k-1), e(k)
  int expected_case;
};

TEST(SwitchingCaseTest, EachOfTheEightSignPatternsSelectsItsCase) {
  // (e, e', e'') sign patterns from the paper's table.
  EXPECT_EQ(SwitchingCase(+1, +1, +1, 1e-6), 1);
  EXPECT_EQ(SwitchingCase(-1, -1, -1, 1e-6), 1);
  EXPECT_EQ(SwitchingCase(+1, +1, -1, 1e-6), 2);
  EXPECT_EQ(SwitchingCase(-1, -1, +1, 1e-6), 2);
  EXPECT_EQ(SwitchingCase(+1, -1, +1, 1e-6), 3);
  EXPECT_EQ(SwitchingCase(-1, +1, -1, 1e-6), 3);
  EXPECT_EQ(SwitchingCase(+1, -1, -1, 1e-6), 4);
  EXPECT_EQ(SwitchingCase(-1, +1, +1, 1e-6), 4);
}

TEST(SwitchingCaseTest, ZerosFallBack) {
  EXPECT_EQ(SwitchingCase(0, 1, 1, 1e-6), 0);
  EXPECT_EQ(SwitchingCase(1, 0, 1, 1e-6), 0);
  EXPECT_EQ(SwitchingCase(1, 1, 0, 1e-6), 0);
  EXPECT_EQ(SwitchingCase(1, 1, 5e-7, 1e-6), 0);  // inside the dead band
}

// Feeds e(k-2), e(k-1), e(k) after a bumpless start at e(k-2) and returns du(k).
double LastIncrement(SwitchingPid& pid, const std::array<double, 3>& e) {
  pid.Reset(0, e[0]);
  pid.Update(e[0]);
  const double before = pid.Update(e[1]);
  return pid.Update(e[2]) - before;
}

TEST(SwitchingPidTest, EachCaseAppliesItsIncrement) {
  const SwitchingPidParams p;
  SwitchingPid pid(p, kPeriod_s);
  // Case 1: e = 0.04, e' = 0.02, e'' = 0.01 (growing, accelerating): kP1 TD1/T e''.
  EXPECT_NEAR(LastIncrement(pid, {0.01, 0.02, 0.04}), 5 * 1 * (0.04 - 0.04 + 0.01), 1e-12);
  EXPECT_EQ(pid.last_case(), 1);
  // Case 2: 0.01, 0.03, 0.04: e' = 0.01 > 0, e'' = -0.01 < 0: kP2 e'.
  EXPECT_NEAR(LastIncrement(pid, {0.01, 0.03, 0.04}), 5 * 0.01, 1e-12);
  EXPECT_EQ(pid.last_case(), 2);
  // Case 3: 0.05, 0.02, 0.01: e' = -0.01, e'' = 0.02: kP3 (e' + T/TI3 e).
  EXPECT_NEAR(LastIncrement(pid, {0.05, 0.02, 0.01}), 3 * (-0.01 + 2 * 0.01), 1e-12);
  EXPECT_EQ(pid.last_case(), 3);
  // Case 4: 0.05, 0.04, 0.02: e' = -0.02, e'' = -0.01: kP4 TD4/T e''.
  EXPECT_NEAR(LastIncrement(pid, {0.05, 0.04, 0.02}), 5 * (-0.01), 1e-12);
  EXPECT_EQ(pid.last_case(), 4);
  // Negative mirror of case 2.
  EXPECT_NEAR(LastIncrement(pid, {-0.01, -0.03, -0.04}), 5 * -0.01, 1e-12);
  EXPECT_EQ(pid.last_case(), 2);
}

TEST(SwitchingPidTest, ZeroDifferenceFallsBackToTheTraditionalIncrement) {
  SwitchingPid pid(SwitchingPidParams{}, kPeriod_s);
  // e(k) = e(k-1): e' = 0 -> eq. 3.
  EXPECT_NEAR(LastIncrement(pid, {0.01, 0.03, 0.03}), 20 * 0.03 - 15 * 0.03 + 5 * 0.01, 1e-12);
  EXPECT_EQ(pid.last_case(), 0);
}

TEST(SwitchingPidTest, AntiWindupHoldsUInRange) {
  SwitchingPid pid(SwitchingPidParams{}, kPeriod_s);
  pid.Reset(0, 0);
  double e = 0.1;
  for (int i = 0; i < 1000; ++i) {
    e = e * 1.05 + 0.01;  // growing, accelerating: case 1 all along
    const double u = pid.Update(e);
    ASSERT_GE(u, -1);
    ASSERT_LE(u, 1);
  }
  EXPECT_LT(pid.Update(-0.5), 1.0);
}

TEST(SwitchingPidTest, HysteresisHoldsTheCaseUntilTheNewOneRepeats) {
  SwitchingPidParams p;
  p.hold_samples = 3;
  SwitchingPid pid(p, kPeriod_s);
  pid.Reset(0, 0.01);
  // Growing and accelerating errors: case 1 appears from the second update on, but is
  // adopted only once it has been seen three times in a row.
  const double errors[] = {0.01, 0.02, 0.04, 0.08, 0.16};
  const int expected[] = {0, 0, 0, 1, 1};
  for (int i = 0; i < 5; ++i) {
    pid.Update(errors[i]);
    EXPECT_EQ(pid.last_case(), expected[i]) << i;
  }
}

TEST(SwitchingPidTest, IntegralInEveryCaseAddsTheIntegralStep) {
  SwitchingPidParams p;
  p.integral_in_every_case = true;
  SwitchingPid pid(p, kPeriod_s);
  EXPECT_NEAR(LastIncrement(pid, {0.01, 0.03, 0.04}), 5 * 0.01 + 10 * 0.04, 1e-12);
  EXPECT_EQ(pid.last_case(), 2);
}

}  // namespace
}  // namespace furrow
