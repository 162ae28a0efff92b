// Largest-Triangle-Three-Buckets; see api/downsample.h.
#include "api/downsample.h"

#include <cmath>

namespace furrow::api {

std::vector<std::size_t> LttbIndices(const std::vector<double>& x, const std::vector<double>& y,
                                     std::size_t points) {
  const std::size_t n = x.size();
  std::vector<std::size_t> picked;
  if (n <= points) {
    picked.reserve(n);
    for (std::size_t i = 0; i < n; ++i) picked.push_back(i);
    return picked;
  }
  picked.push_back(0);
  if (points < 3) {
    picked.push_back(n - 1);
    return picked;
  }
  picked.reserve(points);
  // The n - 2 inner points split into points - 2 buckets of (fractional) width `every`.
  const double every = static_cast<double>(n - 2) / static_cast<double>(points - 2);
  // Inner bucket b spans [bucket_begin(b), bucket_begin(b + 1)); the last one ends at n - 1.
  const std::size_t buckets = points - 2;
  auto bucket_begin = [&](std::size_t bucket) {
    if (bucket == buckets) return n - 1;
    return 1 + static_cast<std::size_t>(std::floor(every * static_cast<double>(bucket)));
  };
  std::size_t previous = 0;
  for (std::size_t bucket = 0; bucket < buckets; ++bucket) {
    const std::size_t begin = bucket_begin(bucket);
    const std::size_t end = bucket_begin(bucket + 1);
    // The next bucket's mean; after the last bucket, the last point alone.
    const std::size_t next_begin = end;
    const std::size_t next_end = bucket + 1 == buckets ? n : bucket_begin(bucket + 2);
    double mean_x = 0, mean_y = 0;
    for (std::size_t i = next_begin; i < next_end; ++i) {
      mean_x += x[i];
      mean_y += y[i];
    }
    const double count = static_cast<double>(next_end - next_begin);
    mean_x /= count;
    mean_y /= count;
    double best_area = -1;
    std::size_t best = begin;
    for (std::size_t i = begin; i < end; ++i) {
      // Twice the triangle's area; the factor does not change the comparison.
      const double area = std::abs((x[previous] - mean_x) * (y[i] - y[previous]) -
                                   (x[previous] - x[i]) * (mean_y - y[previous]));
      if (area > best_area) {
        best_area = area;
        best = i;
      }
    }
    picked.push_back(best);
    previous = best;
  }
  picked.push_back(n - 1);
  return picked;
}

}  // namespace furrow::api
