// ChildProcess: a program under test as a child process (furrowd, furrow-agent, a fake robot
// base), with its stderr captured.
//
// Contract: Start() runs `binary args...` with the test's environment minus every FURROW_*
// variable, plus `env`. The child's stderr is drained on a thread into a buffer that tests can
// read (StderrText(), LogEvents() for JSON-line logs). The child gets SIGKILL when the test
// thread that started it dies, and the destructor kills it if it still runs, so a failing test
// leaves no process behind. Only async-signal-safe calls run between fork() and exec(). Every
// timeout_s is scaled by FURROW_TEST_TIMEOUT_SCALE for sanitizer builds (support/timeout_scale.h).
#pragma once

#include <sys/types.h>

#include <condition_variable>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "engine/status.h"

namespace furrow::testing {

using EnvList = std::vector<std::pair<std::string, std::string>>;

class ChildProcess {
 public:
  static StatusOr<std::unique_ptr<ChildProcess>> Start(const std::string& binary,
                                                       const std::vector<std::string>& args,
                                                       const EnvList& env = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool running() const { return pid_ > 0; }

  std::string StderrText() const;
  // The stderr lines that parse as JSON objects, optionally only those with "event" == event.
  std::vector<nlohmann::json> LogEvents(std::string_view event = "") const;
  // Waits until at least `count` log lines with "event" == event are in the buffer (false on
  // timeout, or when the child closed stderr first).
  bool WaitForLogEvent(std::string_view event, double timeout_s, size_t count = 1) const;

  // Sends `signal` and waits for the exit. Returns the exit code (128 + n when killed by
  // signal n); kInternal if it did not exit in time (it is then killed).
  StatusOr<int> Stop(double timeout_s = 20, int signal = 15 /* SIGTERM */);
  // SIGKILL and reap.
  void Kill();

 private:
  ChildProcess() = default;
  void Reap();

  pid_t pid_ = -1;
  int stderr_fd_ = -1;
  std::thread stderr_thread_;
  mutable std::mutex mu_;
  mutable std::condition_variable stderr_grew_;
  std::string stderr_;          // guarded by mu_
  bool stderr_closed_ = false;  // guarded by mu_
};

// The lines of `text` that parse as JSON objects, optionally only those with "event" == event.
std::vector<nlohmann::json> JsonLogLines(const std::string& text, std::string_view event = "");

struct CommandResult {
  int exit_code = -1;  // 128 + n when killed by signal n
  std::string stdout_text;
  std::string stderr_text;
};

// Runs `binary args...` to completion with the same environment rules; the child is killed
// after `timeout_s`.
CommandResult RunCommand(const std::string& binary, const std::vector<std::string>& args,
                         const EnvList& env = {}, double timeout_s = 30);

}  // namespace furrow::testing
