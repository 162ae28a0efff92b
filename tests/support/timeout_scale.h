// Test timeouts under sanitizers: code runs 2-3x slower under ASan and 5-15x slower under TSan,
// so the waits of tests/support (child processes, log lines, HTTP reads, WaitUntil) last their
// timeout times FURROW_TEST_TIMEOUT_SCALE.
//
// Contract: ScaledTimeout(t) is t times the scale, which is read once per process from
// FURROW_TEST_TIMEOUT_SCALE (a number >= 1; unset, unparsable or smaller: 1, so a Release run
// waits exactly what the test says). deploy/run-sanitizers.sh sets it. Only waits scale: what a
// test checks stays the same, and a wait for something that must not happen only gets longer.
#pragma once

#include <cstdlib>

namespace furrow::testing {

inline double TimeoutScale() {
  static const double scale = [] {
    const char* given = std::getenv("FURROW_TEST_TIMEOUT_SCALE");
    const double parsed = given ? std::strtod(given, nullptr) : 1.0;
    return parsed >= 1.0 ? parsed : 1.0;
  }();
  return scale;
}

inline double ScaledTimeout(double timeout_s) {
  return timeout_s * TimeoutScale();
}

}  // namespace furrow::testing
