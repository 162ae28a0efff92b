// LttbIndices: the chart downsampling of the telemetry endpoint (downsample=lttb).
#include "api/downsample.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace furrow::api {
namespace {

std::vector<double> Range(std::size_t n) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = 0.1 * static_cast<double>(i);
  return x;
}

TEST(LttbTest, ShortSeriesAreKeptWhole) {
  const std::vector<double> x = Range(5), y = {0, 1, 2, 3, 4};
  EXPECT_EQ(LttbIndices(x, y, 5), (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(LttbIndices(x, y, 100), (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_TRUE(LttbIndices({}, {}, 10).empty());
}

TEST(LttbTest, FewerThanThreePointsKeepTheEnds) {
  const std::vector<double> x = Range(50), y(50, 1.0);
  EXPECT_EQ(LttbIndices(x, y, 2), (std::vector<std::size_t>{0, 49}));
  EXPECT_EQ(LttbIndices(x, y, 0), (std::vector<std::size_t>{0, 49}));
}

TEST(LttbTest, OneBucketPicksTheLargestTriangle) {
  // The bucket is points 1..3; with the ends at y = 0, the farthest from the baseline wins.
  const std::vector<double> x = Range(5), y = {0, 1, 0, -2, 0};
  EXPECT_EQ(LttbIndices(x, y, 3), (std::vector<std::size_t>{0, 3, 4}));
}

TEST(LttbTest, KeepsExactlyPointsAscendingWithTheEnds) {
  const std::size_t n = 10007;
  std::vector<double> x = Range(n), y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = std::sin(0.01 * static_cast<double>(i));
  for (std::size_t points : {3u, 4u, 10u, 999u, 10006u}) {
    const std::vector<std::size_t> kept = LttbIndices(x, y, points);
    ASSERT_EQ(kept.size(), points);
    EXPECT_EQ(kept.front(), 0u);
    EXPECT_EQ(kept.back(), n - 1);
    for (std::size_t i = 1; i < kept.size(); ++i) ASSERT_LT(kept[i - 1], kept[i]) << i;
  }
}

TEST(LttbTest, KeepsASpikeThatRegularSamplingDrops) {
  // A lateral error of 0 with one 30 cm excursion between two regular sample points.
  const std::size_t n = 20000;
  std::vector<double> x = Range(n), y(n, 0.0);
  y[12345] = 0.3;
  const std::vector<std::size_t> kept = LttbIndices(x, y, 200);
  EXPECT_NE(std::find(kept.begin(), kept.end(), 12345u), kept.end());
  EXPECT_NE(12345u % (n / 200), 0u);  // every 100th sample would miss it
}

TEST(LttbTest, FollowsBothExtremesOfAnOscillation) {
  const std::size_t n = 100000;
  std::vector<double> x = Range(n), y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = 0.05 * std::sin(0.002 * static_cast<double>(i));
  const std::vector<std::size_t> kept = LttbIndices(x, y, 1000);
  double low = 0, high = 0;
  for (std::size_t i : kept) {
    low = std::min(low, y[i]);
    high = std::max(high, y[i]);
  }
  EXPECT_NEAR(high, 0.05, 1e-4);
  EXPECT_NEAR(low, -0.05, 1e-4);
}

}  // namespace
}  // namespace furrow::api
