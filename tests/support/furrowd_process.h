// FurrowdProcess: the real furrowd binary (FURROWD) as a child process for integration tests.
//
// Contract: Start() runs `furrowd --listen 127.0.0.1:0 --data-dir DIR` plus the extra arguments,
// DIR being a fresh temporary directory (removed by the destructor) unless one is given, as a
// ChildProcess (environment, stderr capture and clean-up as described there). Start() returns
// once furrowd logged its "listening" line (port() is then known) and reads the admin token
// furrowd wrote to DIR/admin.token.
#pragma once

#include <sys/types.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/status.h"
#include "support/child_process.h"
#include "support/http_client.h"

namespace furrow::testing {

struct FurrowdOptions {
  std::vector<std::string> args;  // after --listen and --data-dir (later flags win)
  EnvList env;
  std::string data_dir;  // "" = a fresh temporary directory
  double start_timeout_s = 20;
};

class FurrowdProcess {
 public:
  static StatusOr<std::unique_ptr<FurrowdProcess>> Start(FurrowdOptions options = {});
  ~FurrowdProcess();
  FurrowdProcess(const FurrowdProcess&) = delete;
  FurrowdProcess& operator=(const FurrowdProcess&) = delete;

  uint16_t port() const { return port_; }
  pid_t pid() const { return child_ ? child_->pid() : -1; }
  bool running() const { return child_ && child_->running(); }
  const std::string& data_dir() const { return data_dir_; }
  std::string database_path() const { return data_dir_ + "/furrow.db"; }
  // The admin token furrowd created on its first start ("" if the file does not exist).
  const std::string& admin_token() const { return admin_token_; }
  // A client for this daemon (a new connection per client).
  HttpClient Client(double timeout_s = 10) const { return HttpClient(port_, timeout_s); }

  // Everything furrowd wrote to stderr so far, across restarts.
  std::string StderrText() const;
  // The stderr lines that parse as JSON objects, optionally only those with "event" == event.
  std::vector<nlohmann::json> LogEvents(std::string_view event = "") const;
  // Waits until at least `count` log lines with "event" == event are in the buffer.
  bool WaitForLogEvent(std::string_view event, double timeout_s, size_t count = 1) const;

  // Sends `signal` and waits for the exit. Returns the exit code (128 + n when killed by
  // signal n); kInternal if it did not exit in time (it is then killed).
  StatusOr<int> Stop(double timeout_s = 20, int signal = 15 /* SIGTERM */);
  // SIGKILL and reap.
  void Kill();
  // Stops (SIGTERM) if running, then starts again on the same data dir with the same
  // arguments; the port is a new ephemeral one.
  Status Restart();

 private:
  explicit FurrowdProcess(FurrowdOptions options) : options_(std::move(options)) {}
  Status Launch();
  // Keeps the stopped child's stderr in earlier_stderr_.
  void Retire();

  FurrowdOptions options_;
  std::string data_dir_;
  bool owns_data_dir_ = false;
  uint16_t port_ = 0;
  std::string admin_token_;
  std::unique_ptr<ChildProcess> child_;
  std::string earlier_stderr_;  // of the runs before a restart
};

// Runs `furrowd args...` to completion (for subcommands and --help), with the same
// environment rules as FurrowdProcess; the child is killed after `timeout_s`.
CommandResult RunFurrowd(const std::vector<std::string>& args, const EnvList& env = {},
                         double timeout_s = 30);

}  // namespace furrow::testing
