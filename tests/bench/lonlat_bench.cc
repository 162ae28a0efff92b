// The cost of lon/lat beside x/y: UnprojectToLonLat() per point, as the telemetry CSV and the
// robots resource call it for a geo-referenced field (the projection string parsed each call,
// this thread's PROJ transformation reused).
//
// Run: furrow_bench --benchmark_filter=LonLat
#include <benchmark/benchmark.h>

#include "api/geojson.h"

namespace furrow::api {
namespace {

constexpr char kProjection[] = "EPSG:32632 +e0=649187 +n0=5318235";

void BM_LonLatPerPoint(benchmark::State& state) {
  double x_m = 0;
  for (auto _ : state) {
    x_m = x_m < 500 ? x_m + 0.25 : 0;  // points along a 500 m row
    ApiResult<std::pair<double, double>> lon_lat = UnprojectToLonLat(kProjection, Vec2(x_m, 12));
    benchmark::DoNotOptimize(lon_lat);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_LonLatPerPoint);

}  // namespace
}  // namespace furrow::api
