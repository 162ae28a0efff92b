// Helpers for tests with DDS participants: a DDS domain id of this test process's own, so that
// tests run in parallel (ctest -j) without hearing each other, and a deadline-bounded wait.
//
// Contract: TestDdsDomain() returns the same id in 1..200 on every call within a process, and no
// two live processes on the host that use it get the same id: the process holds an flock on
// /tmp/furrow-dds-domain-<id>.lock until it exits (even by SIGKILL). The search starts at a value
// derived from the pid. A process started by a test with FURROW_TEST_DDS_DOMAIN=<id> in its
// environment uses that id instead (a test binary re-run as a helper child). Other children
// (agents) take the id by --domain; the lock file is opened close-on-exec, never inherited.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

#include "support/timeout_scale.h"

namespace furrow::testing {

inline int TestDdsDomain() {
  static const int domain = [] {
    if (const char* given = std::getenv("FURROW_TEST_DDS_DOMAIN")) return std::atoi(given);
    constexpr int kDomains = 200;
    const int start = static_cast<int>(getpid() % kDomains);
    for (int i = 0; i < kDomains; ++i) {
      const int candidate = 1 + (start + i) % kDomains;
      const std::string path = "/tmp/furrow-dds-domain-" + std::to_string(candidate) + ".lock";
      const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      if (flock(fd, LOCK_EX | LOCK_NB) == 0) return candidate;  // fd stays open: lock held
      close(fd);
    }
    return 1 + start;  // every id taken: share one rather than fail
  }();
  return domain;
}

// Polls `done` every `poll_s` until it returns true (then true) or `timeout_s` (scaled for
// sanitizer builds, support/timeout_scale.h) passes (then false).
template <typename Pred>
bool WaitUntil(Pred done, double timeout_s, double poll_s = 0.002) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(ScaledTimeout(timeout_s)));
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }
  return true;
}

}  // namespace furrow::testing
