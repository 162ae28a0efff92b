// FurrowdProcess: the real furrowd binary (FURROWD) as a child process for integration tests.
//
// Contract: Start() runs `furrowd --listen 127.0.0.1:0 --data-dir DIR` plus the extra arguments,
// DIR being a fresh temporary directory (removed by the destructor) unless one is given. The
// child's environment is the test's minus every FURROW_* variable, plus the given variables.
// Start() returns once furrowd logged its "listening" line (port() is then known) and reads
// the admin token furrowd wrote to DIR/admin.token. The child's stderr is drained on a thread
// into a buffer that tests can read (StderrText(), LogEvents()). The child gets SIGKILL when
// the test thread that started it dies, and the destructor kills it if it still runs, so a
// failing test leaves no daemon behind.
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
#include "support/http_client.h"

namespace furrow::testing {

using EnvList = std::vector<std::pair<std::string, std::string>>;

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
  pid_t pid() const { return pid_; }
  bool running() const { return pid_ > 0; }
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
  // Reaps the child and joins the stderr thread; returns the raw wait status.
  int Reap(int status);

  FurrowdOptions options_;
  std::string data_dir_;
  bool owns_data_dir_ = false;
  pid_t pid_ = -1;
  uint16_t port_ = 0;
  std::string admin_token_;
  int stderr_fd_ = -1;
  std::thread stderr_thread_;
  mutable std::mutex mu_;
  mutable std::condition_variable stderr_grew_;
  std::string stderr_;          // guarded by mu_
  bool stderr_closed_ = false;  // guarded by mu_
};

struct CommandResult {
  int exit_code = -1;  // 128 + n when killed by signal n
  std::string stdout_text;
  std::string stderr_text;
};

// Runs `furrowd args...` to completion (for subcommands and --help), with the same
// environment rules as FurrowdProcess; the child is killed after `timeout_s`.
CommandResult RunFurrowd(const std::vector<std::string>& args, const EnvList& env = {},
                         double timeout_s = 30);

}  // namespace furrow::testing
