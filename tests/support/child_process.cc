#include "support/child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <sstream>

#include "support/timeout_scale.h"

extern char** environ;

namespace furrow::testing {
namespace {

using Clock = std::chrono::steady_clock;

// Every wait here (Stop, WaitForLogEvent, RunCommand) is scaled for sanitizer builds.
Clock::time_point DeadlineIn(double seconds) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(
                            std::chrono::duration<double>(ScaledTimeout(seconds)));
}

int ExitCode(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return -1;
}

// Starts `binary` with `args`; the child's stdout and stderr go to the given descriptors (-1:
// inherited). Everything the child needs is prepared before fork(), since only
// async-signal-safe calls are allowed between fork() and exec() in a threaded process.
StatusOr<pid_t> Spawn(const std::string& binary, const std::vector<std::string>& args,
                      const EnvList& env, int stdout_fd, int stderr_fd) {
  std::vector<std::string> arg_strings = {binary};
  arg_strings.insert(arg_strings.end(), args.begin(), args.end());
  std::vector<std::string> env_strings;
  for (char** entry = environ; *entry != nullptr; ++entry) {
    if (std::strncmp(*entry, "FURROW_", 7) != 0) env_strings.emplace_back(*entry);
  }
  for (const auto& [name, value] : env) env_strings.push_back(name + "=" + value);
  std::vector<char*> argv, envp;
  for (auto& s : arg_strings) argv.push_back(s.data());
  for (auto& s : env_strings) envp.push_back(s.data());
  argv.push_back(nullptr);
  envp.push_back(nullptr);
  const pid_t parent = ::getpid();

  const pid_t pid = ::fork();
  if (pid < 0) return Status::Internal(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // the parent died before prctl
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    if (stdout_fd >= 0) ::dup2(stdout_fd, STDOUT_FILENO);
    if (stderr_fd >= 0) ::dup2(stderr_fd, STDERR_FILENO);
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  return pid;
}

// Waits for `pid` until the deadline; the wait status, or -1 on timeout.
int WaitUntil(pid_t pid, Clock::time_point deadline) {
  while (true) {
    int status = 0;
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) return status;
    if (done < 0 && errno != EINTR) return 0;
    if (Clock::now() >= deadline) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace

StatusOr<std::unique_ptr<ChildProcess>> ChildProcess::Start(const std::string& binary,
                                                            const std::vector<std::string>& args,
                                                            const EnvList& env) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return Status::Internal("pipe2 failed");
  StatusOr<pid_t> pid = Spawn(binary, args, env, -1, fds[1]);
  ::close(fds[1]);
  if (!pid.ok()) {
    ::close(fds[0]);
    return pid.status();
  }
  std::unique_ptr<ChildProcess> child(new ChildProcess());
  child->pid_ = *pid;
  child->stderr_fd_ = fds[0];
  ChildProcess* self = child.get();
  child->stderr_thread_ = std::thread([self] {
    char chunk[4096];
    ssize_t n;
    while ((n = ::read(self->stderr_fd_, chunk, sizeof(chunk))) != 0) {
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) break;
      std::lock_guard<std::mutex> lock(self->mu_);
      self->stderr_.append(chunk, static_cast<size_t>(n));
      self->stderr_grew_.notify_all();
    }
    std::lock_guard<std::mutex> lock(self->mu_);
    self->stderr_closed_ = true;
    self->stderr_grew_.notify_all();
  });
  return child;
}

ChildProcess::~ChildProcess() {
  Kill();
}

void ChildProcess::Reap() {
  pid_ = -1;
  if (stderr_thread_.joinable()) stderr_thread_.join();
  if (stderr_fd_ >= 0) ::close(stderr_fd_);
  stderr_fd_ = -1;
}

StatusOr<int> ChildProcess::Stop(double timeout_s, int signal) {
  if (pid_ <= 0) return Status(StatusCode::kFailedPrecondition, "the process is not running");
  ::kill(pid_, signal);
  const int status = WaitUntil(pid_, DeadlineIn(timeout_s));
  if (status == -1) {
    Kill();
    return Status::Internal("the process did not exit within " + std::to_string(timeout_s) + " s");
  }
  Reap();
  return ExitCode(status);
}

void ChildProcess::Kill() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGKILL);
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  Reap();
}

std::string ChildProcess::StderrText() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stderr_;
}

std::vector<nlohmann::json> JsonLogLines(const std::string& text, std::string_view event) {
  std::istringstream lines(text);
  std::vector<nlohmann::json> events;
  for (std::string line; std::getline(lines, line);) {
    auto json = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (json.is_object() && (event.empty() || json.value("event", "") == event)) {
      events.push_back(std::move(json));
    }
  }
  return events;
}

std::vector<nlohmann::json> ChildProcess::LogEvents(std::string_view event) const {
  return JsonLogLines(StderrText(), event);
}

bool ChildProcess::WaitForLogEvent(std::string_view event, double timeout_s, size_t count) const {
  const Clock::time_point deadline = DeadlineIn(timeout_s);
  while (LogEvents(event).size() < count) {
    std::unique_lock<std::mutex> lock(mu_);
    if (stderr_closed_ || stderr_grew_.wait_until(lock, deadline) == std::cv_status::timeout) {
      lock.unlock();
      return LogEvents(event).size() >= count;
    }
  }
  return true;
}

CommandResult RunCommand(const std::string& binary, const std::vector<std::string>& args,
                         const EnvList& env, double timeout_s) {
  CommandResult result;
  int out[2], err[2];
  if (::pipe2(out, O_CLOEXEC) != 0) return result;
  if (::pipe2(err, O_CLOEXEC) != 0) {
    ::close(out[0]);
    ::close(out[1]);
    return result;
  }
  auto pid = Spawn(binary, args, env, out[1], err[1]);
  ::close(out[1]);
  ::close(err[1]);
  const Clock::time_point deadline = DeadlineIn(timeout_s);
  pollfd fds[2] = {{out[0], POLLIN, 0}, {err[0], POLLIN, 0}};
  std::string* sinks[2] = {&result.stdout_text, &result.stderr_text};
  int open_pipes = pid.ok() ? 2 : 0;
  while (open_pipes > 0 && Clock::now() < deadline) {
    const auto left_ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (::poll(fds, 2, static_cast<int>(std::max<int64_t>(left_ms, 0))) <= 0) continue;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      char chunk[4096];
      const ssize_t n = ::read(fds[i].fd, chunk, sizeof(chunk));
      if (n > 0) {
        sinks[i]->append(chunk, static_cast<size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        fds[i].fd = -1;
        --open_pipes;
      }
    }
  }
  ::close(out[0]);
  ::close(err[0]);
  if (!pid.ok()) return result;
  int status = WaitUntil(*pid, deadline);
  if (status == -1) {
    ::kill(*pid, SIGKILL);
    ::waitpid(*pid, &status, 0);
  }
  result.exit_code = ExitCode(status);
  return result;
}

}  // namespace furrow::testing
