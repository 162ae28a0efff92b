// Helpers shared by the resource handlers: bodies, ids, pagination, ETags, negotiation.
#include <strings.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <ctime>

#include "api/codec.h"
#include "api/geojson.h"
#include "routes.h"
#include "storage/errors.h"

namespace furrow::api {
namespace {

std::optional<int64_t> ParseInt64(std::string_view text) {
  int64_t value = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || text.empty()) return std::nullopt;
  return value;
}

constexpr std::string_view kPageTokenPrefix = "after:";

// A locked or failing database usually recovers within a busy_timeout (5 s) or two.
constexpr int kStoreRetryAfterS = 2;

}  // namespace

std::string MediaType(std::string_view value) {
  value = value.substr(0, value.find(';'));
  while (!value.empty() && value.front() == ' ') value.remove_prefix(1);
  while (!value.empty() && value.back() == ' ') value.remove_suffix(1);
  std::string type(value);
  for (char& c : type) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return type;
}

HttpResponse JsonResponse(int status, std::string body, std::string_view content_type) {
  HttpResponse response;
  response.status = status;
  response.SetHeader("Content-Type", std::string(content_type));
  response.body = std::move(body);
  return response;
}

HttpResponse StoreProblem(const Status& status, const RoutedRequest& request) {
  switch (status.code()) {
    case StatusCode::kNotFound:
      return ProblemResponse(404, status.message(), request.http.target);
    case StatusCode::kFailedPrecondition:
      return ProblemResponse(409, status.message(), request.http.target);
    case StatusCode::kResourceExhausted:
      // The store's message quotes SQL; the client needs what happened and what to do.
      return ProblemResponse(507,
                             "the disk holding furrowd's database is full: nothing was stored; "
                             "retry once space is freed on the data dir",
                             request.http.target);
    case StatusCode::kUnavailable: {
      HttpResponse response =
          ProblemResponse(503, status.message() + "; retry later", request.http.target);
      response.SetHeader("Retry-After", std::to_string(kStoreRetryAfterS));
      return response;
    }
    default:
      return ProblemResponse(500, status.message(), request.http.target);
  }
}

HttpResponse InvalidProblem(const ApiError& error, const RoutedRequest& request) {
  return ProblemResponse(422, error.detail, request.http.target, error.pointer);
}

std::optional<std::string> RequireMediaType(const RoutedRequest& request,
                                            const std::vector<std::string>& allowed,
                                            HttpResponse* problem) {
  std::string type = MediaType(request.http.Header("content-type"));
  if (std::find(allowed.begin(), allowed.end(), type) != allowed.end()) return type;
  std::string list, header;
  for (std::size_t i = 0; i < allowed.size(); ++i) {
    const bool last = i + 1 == allowed.size();
    list += (i == 0 ? "" : last ? " or " : ", ") + allowed[i];
    header += (i == 0 ? "" : ", ") + allowed[i];
  }
  *problem = ProblemResponse(415,
                             (type.empty() ? std::string("the request has no Content-Type")
                                           : "Content-Type " + type + " is not accepted") +
                                 "; send " + list,
                             request.http.target);
  problem->SetHeader("Accept-Post", header);
  return std::nullopt;
}

std::optional<nlohmann::json> ReadJsonBody(const RoutedRequest& request,
                                           const std::vector<std::string>& allowed,
                                           HttpResponse* problem) {
  if (!RequireMediaType(request, allowed, problem)) return std::nullopt;
  ApiResult<nlohmann::json> json = ParseJson(request.http.body);
  if (!json.ok()) {
    *problem = BodyProblem(json.error(), request);
    return std::nullopt;
  }
  return std::move(json).value();
}

HttpResponse BodyProblem(const ApiError& error, const RoutedRequest& request) {
  return IsJsonSyntaxError(error) ? ProblemResponse(400, error.detail, request.http.target)
                                  : InvalidProblem(error, request);
}

std::optional<int64_t> PathId(const RoutedRequest& request, HttpResponse* problem,
                              const std::string& name) {
  const std::string& text = request.path_params.at(name);
  std::optional<int64_t> id = ParseInt64(text);
  if (!id || *id <= 0) {
    *problem = ProblemResponse(404,
                               "no resource has the id \"" + text +
                                   "\" (ids are positive "
                                   "integers)",
                               request.http.target);
    return std::nullopt;
  }
  return id;
}

std::optional<int64_t> QueryInteger(const RoutedRequest& request, const std::string& name,
                                    int64_t min, int64_t max, int64_t fallback,
                                    HttpResponse* problem) {
  auto it = request.query.find(name);
  if (it == request.query.end()) return fallback;
  std::optional<int64_t> value = ParseInt64(it->second);
  if (!value || *value < min || *value > max) {
    *problem = ProblemResponse(400,
                               "query parameter " + name + " must be an integer in [" +
                                   std::to_string(min) + ", " + std::to_string(max) + "], not \"" +
                                   it->second + "\"",
                               request.http.target);
    return std::nullopt;
  }
  return value;
}

std::optional<storage::ListQuery> ReadPage(const ServiceContext& context,
                                           const RoutedRequest& request, HttpResponse* problem) {
  storage::ListQuery page;
  std::optional<int64_t> size = QueryInteger(request, "page_size", 1, context.options.max_page_size,
                                             context.options.default_page_size, problem);
  if (!size) return std::nullopt;
  page.limit = static_cast<int>(*size);
  auto token = request.query.find("page_token");
  if (token != request.query.end() && !token->second.empty()) {
    std::string_view text = token->second;
    std::optional<int64_t> after;
    if (text.substr(0, kPageTokenPrefix.size()) == kPageTokenPrefix) {
      after = ParseInt64(text.substr(kPageTokenPrefix.size()));
    }
    if (!after || *after < 0) {
      *problem = ProblemResponse(
          400, "page_token \"" + token->second + "\" is not a token this server issued",
          request.http.target);
      return std::nullopt;
    }
    page.after_id = *after;
  }
  return page;
}

std::string NextPageToken(int64_t last_id, std::size_t rows, int page_size) {
  if (rows < static_cast<std::size_t>(page_size)) return "";
  return std::string(kPageTokenPrefix) + std::to_string(last_id);
}

void SetETag(HttpResponse* response, const std::string& etag) {
  response->SetHeader("ETag", "\"" + etag + "\"");
  response->SetHeader("Cache-Control", "private, no-cache");
}

std::optional<HttpResponse> NotModified(const RoutedRequest& request, const std::string& etag) {
  std::string_view header = request.http.Header("if-none-match");
  if (header.empty()) return std::nullopt;
  const std::string quoted = "\"" + etag + "\"";
  bool match = false;
  std::size_t start = 0;
  while (start < header.size() && !match) {
    std::size_t end = header.find(',', start);
    if (end == std::string_view::npos) end = header.size();
    std::string_view tag = header.substr(start, end - start);
    while (!tag.empty() && tag.front() == ' ') tag.remove_prefix(1);
    while (!tag.empty() && tag.back() == ' ') tag.remove_suffix(1);
    if (tag.substr(0, 2) == "W/") tag.remove_prefix(2);
    match = tag == "*" || tag == quoted;
    start = end + 1;
  }
  if (!match) return std::nullopt;
  HttpResponse response;
  response.status = 304;
  SetETag(&response, etag);
  return response;
}

std::optional<std::string> Negotiate(const HttpRequest& request,
                                     const std::vector<std::string>& offered) {
  std::string_view accept = request.Header("accept");
  if (accept.empty()) return offered.front();
  // Takes the first acceptable element in header order; q-values other than q=0 are treated
  // alike (clients here name one type).
  std::size_t start = 0;
  while (start < accept.size()) {
    std::size_t end = accept.find(',', start);
    if (end == std::string_view::npos) end = accept.size();
    std::string_view element = accept.substr(start, end - start);
    start = end + 1;
    if (element.find("q=0") != std::string_view::npos &&
        element.find("q=0.") == std::string_view::npos) {
      continue;
    }
    const std::string type = MediaType(element);
    if (type == "*/*") return offered.front();
    for (const std::string& media : offered) {
      if (type == media) return media;
      const std::size_t slash = media.find('/');
      if (type == media.substr(0, slash) + "/*") return media;
    }
  }
  return std::nullopt;
}

std::optional<storage::MissionRecord> ReadMission(const ServiceContext& context,
                                                  const RoutedRequest& request,
                                                  HttpResponse* problem) {
  std::optional<int64_t> id = PathId(request, problem);
  if (!id) return std::nullopt;
  StatusOr<storage::MissionRecord> record = context.store().GetMission(*id);
  if (!record.ok()) {
    *problem = StoreProblem(record.status(), request);
    return std::nullopt;
  }
  return std::move(record).value();
}

StatusOr<std::string> MissionProjection(const ServiceContext& context, int64_t mission_id) {
  StatusOr<storage::MissionRecord> mission = context.store().GetMission(mission_id);
  if (!mission.ok()) return mission.status();
  StatusOr<storage::FieldRecord> field = context.store().GetField(mission->field_id);
  if (!field.ok()) return field.status();
  return field->projection;
}

std::optional<std::pair<double, double>> RoundedLonLat(std::string_view projection, double x_m,
                                                       double y_m) {
  if (projection.empty()) return std::nullopt;
  ApiResult<std::pair<double, double>> lon_lat = UnprojectToLonLat(projection, Vec2(x_m, y_m));
  if (!lon_lat.ok()) return std::nullopt;
  const double scale = std::pow(10.0, kLonLatDecimals);
  return std::make_pair(std::round(lon_lat->first * scale) / scale,
                        std::round(lon_lat->second * scale) / scale);
}

std::string IsoTime(int64_t unix_ms) {
  const std::time_t seconds = static_cast<std::time_t>(unix_ms / 1000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[40];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  char full[48];
  std::snprintf(full, sizeof full, "%s.%03dZ", text, static_cast<int>(unix_ms % 1000));
  return full;
}

namespace {

// Leaves *claim empty when the header is absent; false with a 400 problem for a bad key.
bool ReadIdempotencyClaim(const RoutedRequest& request,
                          std::optional<storage::IdempotencyClaim>* claim, HttpResponse* problem) {
  auto it = request.http.headers.find("idempotency-key");
  if (it == request.http.headers.end()) return true;
  if (it->second.empty() || it->second.size() > 200) {
    *problem =
        ProblemResponse(400, "Idempotency-Key must be 1 to 200 characters", request.http.target);
    return false;
  }
  // The query is part of the request (POST /v1/fields?feature=North): a key reused with another
  // query is a different request. Without one the hash is the body's alone, as it always was.
  std::string hash = Sha256Hex(request.http.body);
  if (!request.query.empty()) {
    std::string query;  // each key and value length-prefixed, in key order: unambiguous
    for (const auto& [key, value] : request.query) {
      query += std::to_string(key.size()) + ":" + key + std::to_string(value.size()) + ":" + value;
    }
    hash += Sha256Hex(query);
  }
  *claim = storage::IdempotencyClaim{request.http.method + " " + request.path, it->second,
                                     std::move(hash)};
  return true;
}

}  // namespace

HttpResponse IdempotentCreate(const ServiceContext& context, const RoutedRequest& request,
                              const CreateStep& create, const RespondStep& respond) {
  HttpResponse problem;
  std::optional<storage::IdempotencyClaim> claim;
  if (!ReadIdempotencyClaim(request, &claim, &problem)) return problem;
  auto replay = [&](const storage::InsertOutcome& stored) {
    if (stored.stored_request_hash != claim->request_hash) {
      return ProblemResponse(422,
                             "Idempotency-Key \"" + claim->key +
                                 "\" was already used with a different request body or query",
                             request.http.target);
    }
    HttpResponse response = respond(stored.id);
    if (response.status == 201) response.SetHeader("Idempotent-Replayed", "true");
    return response;
  };
  if (claim) {
    // Checked before the work (planning can take a second), and again by the insert itself.
    StatusOr<std::optional<storage::InsertOutcome>> stored =
        context.store().LookupIdempotency(claim->scope, claim->key);
    if (!stored.ok()) return StoreProblem(stored.status(), request);
    if (*stored) return replay(**stored);
  }
  std::optional<storage::InsertOutcome> outcome = create(claim ? &*claim : nullptr, &problem);
  if (!outcome) return problem;
  if (outcome->replayed) return replay(*outcome);
  return respond(outcome->id);
}

}  // namespace furrow::api
