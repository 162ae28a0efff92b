#include "server/log.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>

namespace furrow::server {

const char* LogLevelName(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug:
      return "debug";
    case LogLevel::kInfo:
      return "info";
    case LogLevel::kWarn:
      return "warn";
    case LogLevel::kError:
      return "error";
  }
  return "info";
}

std::optional<LogLevel> ParseLogLevel(std::string_view name) {
  for (LogLevel level : {LogLevel::kDebug, LogLevel::kInfo, LogLevel::kWarn, LogLevel::kError}) {
    if (name == LogLevelName(level)) return level;
  }
  return std::nullopt;
}

Logger::Sink Logger::StderrSink() {
  return [](std::string_view line) {
    // One write(2) per line (retried only if the kernel took part of it).
    while (!line.empty()) {
      const ssize_t n = ::write(STDERR_FILENO, line.data(), line.size());
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return;
      line.remove_prefix(static_cast<size_t>(n));
    }
  };
}

Logger::Logger(LogLevel min_level, Sink sink) : min_level_(min_level), sink_(std::move(sink)) {}

std::string FormatIsoUtc(int64_t unix_ms) {
  const std::time_t seconds = static_cast<std::time_t>(unix_ms / 1000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[40];
  const size_t n = std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%S", &utc);
  std::snprintf(text + n, sizeof(text) - n, ".%03dZ", static_cast<int>(unix_ms % 1000));
  return text;
}

namespace {

// `text` cut to at most kMaxLogStringBytes bytes, without splitting a UTF-8 sequence.
std::string TruncatedString(const std::string& text) {
  std::size_t keep = kMaxLogStringBytes;
  while (keep > 0 && (static_cast<unsigned char>(text[keep]) & 0xC0) == 0x80) --keep;
  return text.substr(0, keep) + std::string(kLogTruncationMarker) + std::to_string(text.size()) +
         " bytes]";
}

// `value` with every string and array bounded as the header says.
nlohmann::json Bounded(const nlohmann::json& value) {
  if (value.is_string()) {
    const std::string& text = value.get_ref<const std::string&>();
    return text.size() > kMaxLogStringBytes ? nlohmann::json(TruncatedString(text)) : value;
  }
  if (value.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [key, item] : value.items()) out[key] = Bounded(item);
    return out;
  }
  if (value.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (std::size_t i = 0; i < std::min(value.size(), kMaxLogArrayItems); ++i) {
      out.push_back(Bounded(value[i]));
    }
    if (value.size() > kMaxLogArrayItems) {
      out.push_back("[truncated: " + std::to_string(value.size()) + " items]");
    }
    return out;
  }
  return value;
}

}  // namespace

void Logger::Log(LogLevel level, std::string_view event, const nlohmann::json& fields) {
  if (level >= min_level_) Write(level, event, fields);
}

void Logger::Lifecycle(std::string_view event, const nlohmann::json& fields) {
  Write(LogLevel::kInfo, event, fields);
}

void Logger::Write(LogLevel level, std::string_view event, const nlohmann::json& fields) {
  const int64_t now_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count();
  nlohmann::ordered_json line = {
      {"ts", FormatIsoUtc(now_ms)}, {"level", LogLevelName(level)}, {"event", event}};
  if (fields.is_object()) {
    for (const auto& [key, value] : fields.items()) line[key] = Bounded(value);
  }
  // Invalid UTF-8 from the wire (a peer's target) is replaced rather than thrown on.
  std::string text = line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  text += '\n';
  std::lock_guard<std::mutex> lock(mu_);
  sink_(text);
}

api::HeaderVerdict RequestLog::Admit(const api::HttpRequest& header_only) {
  return inner_->Admit(header_only);
}

api::HttpResponse RequestLog::Handle(const api::HttpRequest& request) {
  return inner_->Handle(request);
}

void RequestLog::Observe(const api::HttpRequest& request, const api::HttpResponse& response,
                         double duration_s) {
  std::string route = response.route;
  if (route.empty()) route = request.target.substr(0, request.target.find('?'));
  logger_->Log(response.status >= 500 ? LogLevel::kError : LogLevel::kInfo, "request",
               {{"method", request.method},
                {"route", route},
                {"status", response.status},
                {"duration_ms", std::round(duration_s * 1e6) / 1e3},
                {"peer", request.peer}});
  inner_->Observe(request, response, duration_s);
}

}  // namespace furrow::server
