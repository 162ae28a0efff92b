// Shape-preserving downsampling of a time series for charts.
//
// Contract: LttbIndices() is Largest-Triangle-Three-Buckets (S. Steinarsson, "Downsampling Time
// Series for Visual Representation", 2013) on the points (x[i], y[i]) with x ascending. It
// returns ascending indices into the series: all of them when x.size() <= points, otherwise
// exactly `points` of them, always the first and the last, and one per bucket between them
// (the one spanning the largest triangle with the previous pick and the next bucket's mean), so
// that peaks survive where every-n-th sampling would drop them. points < 3 keeps the first and
// the last only. x and y must be of equal size; non-finite values are not expected.
#pragma once

#include <cstddef>
#include <vector>

namespace furrow::api {

std::vector<std::size_t> LttbIndices(const std::vector<double>& x, const std::vector<double>& y,
                                     std::size_t points);

}  // namespace furrow::api
