// Logger: furrowd's structured log, one JSON object per line on stderr.
//
// Contract: every line is a complete JSON object with at least "ts" (ISO-8601 UTC with
// milliseconds), "level" ("debug", "info", "warn", "error") and "event"; the line is written
// with a single write so that lines from concurrent threads never interleave. Events below the
// configured level are dropped, except lifecycle events (Lifecycle(): listening, shutdown...),
// which are always written, at level "info". Secrets (tokens) are never logged: callers pass
// paths. Fields are bounded, since many carry what a peer sent (a method, a path, a robot id):
// a string longer than kMaxLogStringBytes keeps its first kMaxLogStringBytes bytes (cut at a
// character boundary) followed by kLogTruncationMarker and its full size, e.g.
// "GETGETGET...[truncated: 15360 bytes]"; an array longer than kMaxLogArrayItems keeps its first
// kMaxLogArrayItems items followed by the string "[truncated: N items]". Nested values alike.
// RequestLog wraps an HttpHandler and logs one "request" event per answered request:
// method, route (the response's route template, or the path when no route matched), status,
// duration_ms and peer; 5xx responses are logged at level "error", 499 (the client went away
// before a heavy request's answer, which was not sent) at "info".
#pragma once

#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "api/http.h"

namespace furrow::server {

inline constexpr std::size_t kMaxLogStringBytes = 256;
inline constexpr std::size_t kMaxLogArrayItems = 32;
inline constexpr std::string_view kLogTruncationMarker = "...[truncated: ";

enum class LogLevel { kDebug, kInfo, kWarn, kError };
const char* LogLevelName(LogLevel level);
std::optional<LogLevel> ParseLogLevel(std::string_view name);

class Logger {
 public:
  // Receives each finished line, newline included.
  using Sink = std::function<void(std::string_view line)>;
  static Sink StderrSink();

  explicit Logger(LogLevel min_level = LogLevel::kInfo, Sink sink = StderrSink());

  // Logs {"ts", "level", "event", ...fields}; `fields` must be a JSON object (or null).
  void Log(LogLevel level, std::string_view event, const nlohmann::json& fields = nullptr);
  // Logs at level "info" whatever the configured level: an operator (and a test harness
  // waiting for "listening") must see the daemon start and stop.
  void Lifecycle(std::string_view event, const nlohmann::json& fields = nullptr);

 private:
  void Write(LogLevel level, std::string_view event, const nlohmann::json& fields);

  const LogLevel min_level_;
  const Sink sink_;
  std::mutex mu_;
};

// "2024-05-01T12:00:00.123Z" for a Unix time in milliseconds.
std::string FormatIsoUtc(int64_t unix_ms);

class RequestLog : public api::HttpHandler {
 public:
  // Neither is owned; both must outlive this object.
  RequestLog(api::HttpHandler* inner, Logger* logger) : inner_(inner), logger_(logger) {}

  api::HeaderVerdict Admit(const api::HttpRequest& header_only) override;
  api::HttpResponse Handle(const api::HttpRequest& request) override;
  void Observe(const api::HttpRequest& request, const api::HttpResponse& response,
               double duration_s) override;

 private:
  api::HttpHandler* const inner_;
  Logger* const logger_;
};

}  // namespace furrow::server
