#include "support/furrowd_process.h"

#include <stdlib.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#ifndef FURROWD
#error "FURROWD must name the furrowd binary"
#endif

namespace furrow::testing {
namespace {

std::string ReadFileTrimmed(const std::string& path) {
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  return text;
}

}  // namespace

StatusOr<std::unique_ptr<FurrowdProcess>> FurrowdProcess::Start(FurrowdOptions options) {
  std::unique_ptr<FurrowdProcess> process(new FurrowdProcess(std::move(options)));
  if (process->options_.data_dir.empty()) {
    std::string pattern = (std::filesystem::temp_directory_path() / "furrowd-test-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      return Status::Internal(std::string("mkdtemp: ") + std::strerror(errno));
    }
    process->data_dir_ = pattern;
    process->owns_data_dir_ = true;
  } else {
    process->data_dir_ = process->options_.data_dir;
  }
  if (Status status = process->Launch(); !status.ok()) return status;
  return process;
}

FurrowdProcess::~FurrowdProcess() {
  Kill();
  if (owns_data_dir_) {
    std::error_code ec;
    std::filesystem::remove_all(data_dir_, ec);
  }
}

Status FurrowdProcess::Launch() {
  std::vector<std::string> args = {"--listen", "127.0.0.1:0", "--data-dir", data_dir_};
  args.insert(args.end(), options_.args.begin(), options_.args.end());
  StatusOr<std::unique_ptr<ChildProcess>> child = ChildProcess::Start(FURROWD, args, options_.env);
  if (!child.ok()) return child.status();
  child_ = std::move(child).value();
  if (!child_->WaitForLogEvent("listening", options_.start_timeout_s)) {
    const std::string output = child_->StderrText();
    Kill();
    return Status::Internal("furrowd did not log \"listening\" (stderr: " + output + ")");
  }
  const std::string address = child_->LogEvents("listening").back().value("address", "");
  port_ = static_cast<uint16_t>(std::stoi(address.substr(address.rfind(':') + 1)));
  admin_token_ = ReadFileTrimmed(data_dir_ + "/admin.token");
  return Status::Ok();
}

void FurrowdProcess::Retire() {
  if (!child_) return;
  earlier_stderr_ += child_->StderrText();
  child_.reset();
}

StatusOr<int> FurrowdProcess::Stop(double timeout_s, int signal) {
  if (!running()) return Status(StatusCode::kFailedPrecondition, "furrowd is not running");
  StatusOr<int> code = child_->Stop(timeout_s, signal);
  Retire();
  return code;
}

void FurrowdProcess::Kill() {
  if (child_) child_->Kill();
  Retire();
}

Status FurrowdProcess::Restart() {
  if (running()) {
    auto code = Stop();
    if (!code.ok()) return code.status();
    if (*code != 0) return Status::Internal("furrowd exited with " + std::to_string(*code));
  }
  return Launch();
}

std::string FurrowdProcess::StderrText() const {
  return earlier_stderr_ + (child_ ? child_->StderrText() : "");
}

std::vector<nlohmann::json> FurrowdProcess::LogEvents(std::string_view event) const {
  return JsonLogLines(StderrText(), event);
}

bool FurrowdProcess::WaitForLogEvent(std::string_view event, double timeout_s, size_t count) const {
  const size_t earlier = JsonLogLines(earlier_stderr_, event).size();
  if (earlier >= count) return true;
  return child_ && child_->WaitForLogEvent(event, timeout_s, count - earlier);
}

CommandResult RunFurrowd(const std::vector<std::string>& args, const EnvList& env,
                         double timeout_s) {
  return RunCommand(FURROWD, args, env, timeout_s);
}

}  // namespace furrow::testing
