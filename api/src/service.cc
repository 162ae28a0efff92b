// The service: route matching, authentication, metrics and the top-level error boundary.
#include "api/service.h"

#include <strings.h>

#include <array>
#include <atomic>
#include <cmath>
#include <mutex>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "routes.h"
#include "stream_registry.h"

namespace furrow::api {
namespace {

using storage::Role;

std::vector<std::string> SplitPath(std::string_view path) {
  std::vector<std::string> parts;
  std::size_t start = 1;
  while (start <= path.size()) {
    std::size_t end = path.find('/', start);
    if (end == std::string_view::npos) end = path.size();
    parts.emplace_back(path.substr(start, end - start));
    start = end + 1;
  }
  return parts;
}

bool ContainsEncodedSlash(std::string_view path) {
  for (std::size_t at = path.find('%'); at != std::string_view::npos; at = path.find('%', at + 1)) {
    if (path.size() > at + 2 && path[at + 1] == '2' &&
        (path[at + 2] == 'f' || path[at + 2] == 'F')) {
      return true;
    }
  }
  return false;
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Percent-decoding; '+' is a space in query strings only.
std::optional<std::string> PercentDecode(std::string_view text, bool plus_is_space) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '%') {
      if (i + 2 >= text.size()) return std::nullopt;
      const int hi = HexValue(text[i + 1]), lo = HexValue(text[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      out += static_cast<char>(hi * 16 + lo);
      i += 2;
    } else if (plus_is_space && text[i] == '+') {
      out += ' ';
    } else {
      out += text[i];
    }
  }
  return out;
}

// Matches a path against a template; fills the {name} parameters. A last segment {name...}
// takes the rest of the path ("a/b/c"), at least one segment.
bool MatchTemplate(const std::vector<std::string>& pattern, const std::vector<std::string>& path,
                   std::map<std::string, std::string>* params) {
  constexpr std::string_view kRest = "...}";
  const bool rest =
      !pattern.empty() && pattern.back().size() > kRest.size() + 1 &&
      pattern.back().front() == '{' &&
      pattern.back().compare(pattern.back().size() - kRest.size(), kRest.size(), kRest) == 0;
  if (rest ? path.size() < pattern.size() : pattern.size() != path.size()) return false;
  std::map<std::string, std::string> found;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    const std::string& p = pattern[i];
    if (rest && i + 1 == pattern.size()) {
      std::string joined = path[i];
      for (std::size_t j = i + 1; j < path.size(); ++j) joined += "/" + path[j];
      found[p.substr(1, p.size() - 1 - kRest.size())] = std::move(joined);
    } else if (p.size() > 2 && p.front() == '{' && p.back() == '}') {
      if (path[i].empty()) return false;
      found[p.substr(1, p.size() - 2)] = path[i];
    } else if (p != path[i]) {
      return false;
    }
  }
  *params = std::move(found);
  return true;
}

// The method label: a standard method (RFC 9110, and PATCH) as sent, anything else "other". A
// client may send any token as a method, and a series per token would grow without bound.
std::string MethodLabel(std::string_view method) {
  static constexpr std::string_view kKnown[] = {"GET",   "HEAD",    "POST",    "PUT",  "DELETE",
                                                "PATCH", "OPTIONS", "CONNECT", "TRACE"};
  for (std::string_view known : kKnown) {
    if (method == known) return std::string(known);
  }
  return "other";
}

// Request counts by (route, method, status) and a latency histogram, in Prometheus text format.
// Every label comes from a bounded set: the route is a route template (or "unmatched", never the
// requested path), the method MethodLabel(), the status one the server chose.
class RequestMetrics {
 public:
  static constexpr std::array<double, 12> kBucketsS = {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025,
                                                       0.05,   0.1,   0.25,   0.5,   1,    2.5};

  void Record(const std::string& method, const std::string& route, int status, double duration_s) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++requests_[{route.empty() ? "unmatched" : route, MethodLabel(method), status}];
    Histogram& h = latency_[route.empty() ? "unmatched" : route];
    for (std::size_t i = 0; i < kBucketsS.size(); ++i) {
      if (duration_s <= kBucketsS[i]) ++h.buckets[i];
    }
    ++h.count;
    h.sum_s += duration_s;
  }

  void Write(std::ostringstream& out) const {
    std::lock_guard<std::mutex> lock(mutex_);
    out << "# HELP furrow_http_requests_total HTTP requests by route, method and status.\n"
           "# TYPE furrow_http_requests_total counter\n";
    for (const auto& [key, count] : requests_) {
      out << "furrow_http_requests_total{route=\"" << std::get<0>(key) << "\",method=\""
          << std::get<1>(key) << "\",status=\"" << std::get<2>(key) << "\"} " << count << "\n";
    }
    out << "# HELP furrow_http_request_duration_seconds Time from the request's first byte to "
           "the response's last.\n"
           "# TYPE furrow_http_request_duration_seconds histogram\n";
    for (const auto& [route, h] : latency_) {
      const std::string label = "route=\"" + route + "\"";
      for (std::size_t i = 0; i < kBucketsS.size(); ++i) {
        out << "furrow_http_request_duration_seconds_bucket{" << label << ",le=\"" << kBucketsS[i]
            << "\"} " << h.buckets[i] << "\n";
      }
      out << "furrow_http_request_duration_seconds_bucket{" << label << ",le=\"+Inf\"} " << h.count
          << "\n";
      out << "furrow_http_request_duration_seconds_sum{" << label << "} " << h.sum_s << "\n";
      out << "furrow_http_request_duration_seconds_count{" << label << "} " << h.count << "\n";
    }
  }

 private:
  struct Histogram {
    std::array<int64_t, kBucketsS.size()> buckets{};
    int64_t count = 0;
    double sum_s = 0;
  };
  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, int>, int64_t> requests_;
  std::map<std::string, Histogram> latency_;
};

// Valid token hashes seen so far, so that hot reads do not query the database. Only this process
// deletes tokens (and evicts them here); tokens created elsewhere are found on a cache miss.
class TokenCache {
 public:
  struct Entry {
    Role role = Role::kViewer;
    int64_t id = 0;
  };
  std::optional<Entry> Find(const std::string& hash) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = entries_.find(hash);
    if (it == entries_.end()) return std::nullopt;
    return it->second;
  }
  void Put(const std::string& hash, Entry entry) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (entries_.size() > 10000) entries_.clear();  // bounded; misses just read the database
    entries_[hash] = entry;
  }
  void Clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    entries_.clear();
  }

 private:
  std::mutex mutex_;
  std::unordered_map<std::string, Entry> entries_;
};

class ServiceImpl : public Service {
 public:
  explicit ServiceImpl(const ServiceOptions& options)
      : context_{options},
        streams_(options.max_streams_per_token, options.max_streams_per_address) {
    AddRoutes();
    for (const Route& route : routes_) patterns_.push_back(SplitPath(route.path));
    openapi_ = MarkInternal(BuildOpenApiDocument(routes_));
  }

  HttpResponse Handle(const HttpRequest& request) override {
    try {
      return HandleUnguarded(request);
    } catch (const std::exception& e) {
      return ProblemResponse(500, std::string("internal error: ") + e.what(), request.target);
    } catch (...) {
      return ProblemResponse(500, "internal error", request.target);
    }
  }

  HeaderVerdict Admit(const HttpRequest& header_only) override {
    HeaderVerdict verdict;
    try {
      RouteMatch match = MatchRoute(header_only);
      if (!match.route) {
        verdict.refusal = std::move(match.problem);
        return verdict;
      }
      const bool heavy = match.route->heavy && match.route->heavy(header_only);
      if (!match.route->role) {
        verdict.heavy = heavy;
        return verdict;
      }
      HttpResponse response = Authorize(*match.route, header_only);
      // A 403 comes with a valid token, of too low a role.
      verdict.authenticated = response.status == 0 || response.status == 403;
      if (verdict.authenticated) verdict.caller = CallerOf(header_only);
      if (response.status != 0) {
        response.route = match.route->path;
        verdict.refusal = std::move(response);
      } else {
        verdict.heavy = heavy;
      }
    } catch (const std::exception& e) {
      verdict.refusal =
          ProblemResponse(500, std::string("internal error: ") + e.what(), header_only.target);
    }
    return verdict;
  }

  void Observe(const HttpRequest& request, const HttpResponse& response,
               double duration_s) override {
    metrics_.Record(request.method, response.route, response.status, duration_s);
  }

  std::string MetricsText() const override {
    std::ostringstream out;
    metrics_.Write(out);
    out << "# HELP furrow_telemetry_rows_written_total Telemetry samples stored.\n"
           "# TYPE furrow_telemetry_rows_written_total counter\n"
           "furrow_telemetry_rows_written_total "
        << context_.store().telemetry_writer().RowsWritten() << "\n";
    out << "# HELP furrow_telemetry_busy_retries_total Telemetry batches tried again because "
           "the database was locked.\n"
           "# TYPE furrow_telemetry_busy_retries_total counter\n"
           "furrow_telemetry_busy_retries_total "
        << context_.store().telemetry_writer().BusyRetries() << "\n";
    out << "# HELP furrow_database_size_bytes Database file plus write-ahead log.\n"
           "# TYPE furrow_database_size_bytes gauge\n"
           "furrow_database_size_bytes "
        << context_.store().DatabaseSizeBytes() << "\n";
    if (context_.options.extra_metrics) out << context_.options.extra_metrics();
    return out.str();
  }

  std::string OpenApiDocument() const override { return openapi_; }

 private:
  void AddRoutes() {
    routes_.push_back(
        {"GET",
         "/healthz",
         std::nullopt,
         "Liveness probe",
         {200},
         "",
         "Health",
         {},
         [](const RoutedRequest&) { return JsonResponse(200, R"({"status":"ok"})"); }});
    routes_.push_back({"GET",
                       "/metrics",
                       Role::kViewer,
                       "Prometheus metrics",
                       {200, 401, 403},
                       "",
                       "",
                       {},
                       [this](const RoutedRequest&) {
                         HttpResponse response;
                         response.SetHeader("Content-Type", "text/plain; version=0.0.4");
                         response.body = MetricsText();
                         return response;
                       },
                       nullptr,
                       {{"text/plain", "", "the Prometheus text exposition format 0.0.4"}}});
    routes_.push_back({"GET",
                       "/v1/openapi.json",
                       Role::kViewer,
                       "This OpenAPI document",
                       {200, 401, 403},
                       "",
                       "OpenApiDocument",
                       {},
                       [this](const RoutedRequest&) { return JsonResponse(200, openapi_); }});
    AddFieldRoutes(context_, &routes_);
    AddMissionRoutes(context_, &routes_);
    AddRunRoutes(context_, &routes_);
    AddAsSeededRoutes(context_, &routes_);
    AddTokenRoutes(context_, &routes_);
    AddFleetRoutes(context_, &routes_);
    AddProblemRoutes(&routes_);
    first_web_route_ = routes_.size();
    AddWebRoutes(
        context_,
        [this](const HttpRequest& request) { return CredentialRole(RequestCredential(request)); },
        &routes_);
    // Token deletions must take effect at once: evict the cache after each one, and end the
    // streams the token opened.
    for (Route& route : routes_) {
      if (route.method == "DELETE" && route.path == "/v1/tokens/{id}") {
        route.handler = [this, inner = route.handler](const RoutedRequest& request) {
          HttpResponse response = inner(request);
          tokens_.Clear();
          streams_.EndRevoked();
          return response;
        };
      }
    }
  }

  // What a request's method and path select: a route with its parameters, or the problem
  // (400, 404, 405) when none does.
  struct RouteMatch {
    const Route* route = nullptr;
    std::string path;
    std::map<std::string, std::string> query;
    std::map<std::string, std::string> params;
    HttpResponse problem;
  };

  RouteMatch MatchRoute(const HttpRequest& request) const {
    RouteMatch match;
    const std::size_t query_start = request.target.find('?');
    const std::string_view raw_path = std::string_view(request.target).substr(0, query_start);
    // A proxy may take an encoded '/' for a separator or not: refused, so that nobody routes
    // the path otherwise than we do.
    if (ContainsEncodedSlash(raw_path)) {
      match.problem = ProblemResponse(
          400, "the request path contains an encoded '/' (%2F), which furrowd does not accept",
          request.target);
      return match;
    }
    std::optional<std::string> path = PercentDecode(raw_path, false);
    if (!path || path->empty() || path->front() != '/') {
      match.problem =
          ProblemResponse(400, "the request target is not a valid path", request.target);
      return match;
    }
    if (query_start != std::string::npos) {
      if (!ParseFormEncoded(std::string_view(request.target).substr(query_start + 1),
                            &match.query)) {
        match.problem =
            ProblemResponse(400, "the query string is not valid percent-encoding", request.target);
        return match;
      }
    }
    match.path = std::move(*path);
    const std::vector<std::string> parts = SplitPath(match.path);
    std::vector<std::string> allowed;
    for (std::size_t i = 0; i < routes_.size(); ++i) {
      std::map<std::string, std::string> params;
      if (!MatchTemplate(patterns_[i], parts, &params)) continue;
      const Route& route = routes_[i];
      const bool head_as_get = request.method == "HEAD" && route.method == "GET";
      if (route.method != request.method && !head_as_get) {
        allowed.push_back(route.method);
        if (route.method == "GET") allowed.push_back("HEAD");
        continue;
      }
      match.route = &route;
      match.params = std::move(params);
      return match;
    }
    if (!allowed.empty()) {
      std::string allow;
      for (const std::string& method : allowed) allow += (allow.empty() ? "" : ", ") + method;
      match.problem = ProblemResponse(
          405, "method " + request.method + " is not allowed here; allowed: " + allow,
          request.target);
      match.problem.SetHeader("Allow", allow);
      return match;
    }
    match.problem = ProblemResponse(404, "no route matches " + match.path, request.target);
    return match;
  }

  HttpResponse HandleUnguarded(const HttpRequest& request) {
    RouteMatch match = MatchRoute(request);
    if (!match.route) return std::move(match.problem);
    const Route& route = *match.route;
    HttpResponse response = Authorize(route, request);
    if (response.status == 0) {
      RoutedRequest routed{request, match.path, std::move(match.query), std::move(match.params)};
      response = route.handler(routed);
      if (response.start_stream) CountStream(route, request, &response);
    }
    response.route = route.path;
    return response;
  }

  // Counts a stream against its token's and its address's limits (429 beyond); on a token
  // revocation the stream ends unless its request is still authorised.
  void CountStream(const Route& route, const HttpRequest& request, HttpResponse* response) {
    HttpRequest header_only = request;
    header_only.body.clear();
    std::optional<HttpResponse> refused = streams_.Open(
        CallerOf(request), PeerAddress(request.peer), request.target,
        [this, &route, header_only = std::move(header_only)] {
          return Authorize(route, header_only).status == 0;
        },
        response);
    if (refused) *response = std::move(*refused);
  }

  // Whose quota a stream or a heavy request counts against: its token's id, whether the request
  // came with the token or with a browser session signed in by it (so that signing in again and
  // again does not multiply a token's share); "" when the credential is not valid.
  std::string CallerOf(const HttpRequest& request) {
    const Credential credential = RequestCredential(request);
    if (credential.kind == Credential::Kind::kBearer) {
      StatusOr<std::optional<TokenCache::Entry>> token = FindToken(credential.secret);
      if (token.ok() && *token) return "token " + std::to_string((*token)->id);
    } else if (credential.kind == Credential::Kind::kSession) {
      StatusOr<storage::SessionRecord> session =
          context_.store().FindSessionByHash(Sha256Hex(credential.secret));
      if (session.ok()) return "token " + std::to_string(session->token_id);
    }
    return "";
  }

  // Status 0 means "authorised"; otherwise the 401/403 problem. A write authenticated by the
  // session cookie must come from furrowd's own pages (no cross-site request forgery).
  HttpResponse Authorize(const Route& route, const HttpRequest& request) {
    HttpResponse ok;
    ok.status = 0;
    if (!route.role) return ok;
    const Credential credential = RequestCredential(request);
    if (credential.kind == Credential::Kind::kNone) {
      return Unauthorized(request,
                          "this route needs a bearer token (or the furrow_session cookie of a "
                          "browser signed in at /login)");
    }
    const bool by_session = credential.kind == Credential::Kind::kSession;
    if (by_session && ChangesState(request.method)) {
      const std::string reason = CrossOriginReason(request);
      if (!reason.empty()) return ProblemResponse(403, reason, request.target);
    }
    StatusOr<std::optional<Role>> role = CredentialRole(credential);
    if (!role.ok()) return ProblemResponse(500, role.status().message(), request.target);
    if (!*role) {
      return Unauthorized(request, by_session ? "the session has ended (signed out, expired or its "
                                                "token revoked); sign in again at /login"
                                              : "the bearer token is not valid");
    }
    if (**role < *route.role) {
      return ProblemResponse(403,
                             std::string("this route needs the ") + storage::RoleName(*route.role) +
                                 " role; the token has " + storage::RoleName(**role),
                             request.target);
    }
    return ok;
  }

  StatusOr<std::optional<Role>> CredentialRole(const Credential& credential) {
    switch (credential.kind) {
      case Credential::Kind::kBearer:
        return Verify(credential.secret);
      case Credential::Kind::kSession:
        return SessionRole(context_, credential.secret);
      case Credential::Kind::kNone:
        break;
    }
    return std::optional<Role>();
  }

  // The token's role, nullopt when no token has that hash.
  StatusOr<std::optional<Role>> Verify(const std::string& token) {
    StatusOr<std::optional<TokenCache::Entry>> entry = FindToken(token);
    if (!entry.ok()) return entry.status();
    if (!*entry) return std::optional<Role>();
    return std::optional<Role>((*entry)->role);
  }

  // The token's role and id, from the cache or the store; nullopt when no token has that hash.
  StatusOr<std::optional<TokenCache::Entry>> FindToken(const std::string& token) {
    const std::string hash = Sha256Hex(token);
    if (std::optional<TokenCache::Entry> cached = tokens_.Find(hash)) return cached;
    StatusOr<storage::TokenRecord> record = context_.store().FindTokenByHash(hash);
    if (!record.ok()) {
      if (record.status().code() == StatusCode::kNotFound) {
        return std::optional<TokenCache::Entry>();
      }
      return record.status();
    }
    const TokenCache::Entry entry{record->role, record->id};
    tokens_.Put(hash, entry);
    return std::optional<TokenCache::Entry>(entry);
  }

  static HttpResponse Unauthorized(const HttpRequest& request, std::string_view detail) {
    HttpResponse response = ProblemResponse(401, detail, request.target);
    response.SetHeader("WWW-Authenticate", "Bearer realm=\"furrow\"");
    return response;
  }

  // The dashboard's routes are served but are no part of the v1 API: the document lists them
  // marked x-furrow-internal.
  std::string MarkInternal(const std::string& document) const {
    nlohmann::json parsed = nlohmann::json::parse(document);
    for (std::size_t i = first_web_route_; i < routes_.size(); ++i) {
      std::string method = routes_[i].method;
      for (char& c : method) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      parsed["paths"][OpenApiPath(routes_[i].path)][method]["x-furrow-internal"] = true;
    }
    return parsed.dump(2);
  }

  ServiceContext context_;
  std::size_t first_web_route_ = 0;
  std::vector<Route> routes_;
  std::vector<std::vector<std::string>> patterns_;
  std::string openapi_;
  RequestMetrics metrics_;
  TokenCache tokens_;
  StreamRegistry streams_;
};

}  // namespace

bool ParseFormEncoded(std::string_view text, std::map<std::string, std::string>* fields) {
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('&', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view pair = text.substr(start, end - start);
    if (!pair.empty()) {
      const std::size_t eq = pair.find('=');
      auto key = PercentDecode(pair.substr(0, eq), true);
      auto value = PercentDecode(
          eq == std::string_view::npos ? std::string_view() : pair.substr(eq + 1), true);
      if (!key || !value) return false;
      (*fields)[*key] = *value;
    }
    start = end + 1;
  }
  return true;
}

Credential RequestCredential(const HttpRequest& request) {
  auto authorization = request.headers.find("authorization");
  if (authorization != request.headers.end()) {
    constexpr std::string_view kScheme = "Bearer ";
    const std::string& header = authorization->second;
    if (header.size() > kScheme.size() &&
        strncasecmp(header.data(), kScheme.data(), kScheme.size()) == 0) {
      return {Credential::Kind::kBearer, header.substr(kScheme.size())};
    }
    return {};  // another scheme (Basic): not a bearer token, whatever the cookies say
  }
  // Cookie: a=1; furrow_session=...; b=2
  std::string_view cookies = request.Header("cookie");
  while (!cookies.empty()) {
    const std::size_t end = std::min(cookies.find(';'), cookies.size());
    std::string_view pair = cookies.substr(0, end);
    cookies.remove_prefix(end == cookies.size() ? end : end + 1);
    while (!pair.empty() && pair.front() == ' ') pair.remove_prefix(1);
    const std::size_t eq = pair.find('=');
    if (eq != std::string_view::npos && pair.substr(0, eq) == kSessionCookie &&
        eq + 1 < pair.size()) {
      return {Credential::Kind::kSession, std::string(pair.substr(eq + 1))};
    }
  }
  return {};
}

std::unique_ptr<Service> NewService(const ServiceOptions& options) {
  return std::make_unique<ServiceImpl>(options);
}

}  // namespace furrow::api
