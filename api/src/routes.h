// The v1 route table and what its handlers share. Private to the api library.
//
// A handler gets the matched request (path parameters decoded), the caller's role and the
// service's dependencies, and returns a complete response; errors are problem responses.
#pragma once

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "api/codec.h"
#include "api/http.h"
#include "api/service.h"
#include "storage/store.h"

namespace furrow::api {

// A request after routing: the path split from the query, path parameters by name.
struct RoutedRequest {
  const HttpRequest& http;
  std::string path;
  std::map<std::string, std::string> query;        // decoded; the last value of a repeated key
  std::map<std::string, std::string> path_params;  // {id} -> "12"
};

using RouteHandler = std::function<HttpResponse(const RoutedRequest&)>;

// A representation of a route's success body besides application/json and its schema.
struct ResponseMedia {
  std::string media_type;   // e.g. "text/csv"
  std::string schema;       // components/schemas name; "" for a text body (any JSON value for a
                            // JSON type)
  std::string description;  // a text body: what it holds
  // Error statuses that answer this body too (the login form shown again on a 401).
  std::vector<int> error_statuses = {};
};

struct Route {
  std::string method;
  // Template, e.g. "/v1/fields/{id}"; a last segment "{name...}" takes the rest of the path.
  std::string path;
  std::optional<storage::Role> role;      // nullopt: open to everyone
  std::string summary;                    // one line, for the OpenAPI document
  std::vector<int> statuses;              // documented response codes
  std::string request_schema;             // components/schemas name, "" when no body
  std::string response_schema;            // components/schemas name of the success body, or ""
  std::vector<std::string> query_params;  // documented query parameters
  RouteHandler handler;
  // Whether a request of the route is CPU-heavy (planning, reports, renders of a whole mission):
  // the server runs those on its worker pool, and the handler checks request.http.Cancelled()
  // where it can stop. Null: never heavy.
  bool (*heavy)(const HttpRequest& request) = nullptr;
  // The success body's other representations (chosen by Accept), or its only ones when
  // response_schema is "".
  std::vector<ResponseMedia> media = {};
};
// Every request of the route is heavy.
inline bool AlwaysHeavy(const HttpRequest&) {
  return true;
}

// The service's dependencies, as the resource handlers see them.
struct ServiceContext {
  ServiceOptions options;
  storage::Store& store() const { return *options.store; }
};

// Each resource module adds its routes.
void AddFieldRoutes(const ServiceContext& context, std::vector<Route>* routes);
void AddMissionRoutes(const ServiceContext& context, std::vector<Route>* routes);
// A mission's runs (api/src/runs.cc).
void AddRunRoutes(const ServiceContext& context, std::vector<Route>* routes);
void AddTokenRoutes(const ServiceContext& context, std::vector<Route>* routes);
// GET /v1/missions/{id}/as-seeded: the as-seeded map as GeoJSON (api/src/as_seeded.cc).
void AddAsSeededRoutes(const ServiceContext& context, std::vector<Route>* routes);
// The report's "as_seeded" member for a run (its telemetry rows given, `run` null for a mission
// never dispatched): the map of the run and of the runs it resumes (its resumed_from_run_id
// chain), their ids in "runs"; null without rows in any of them. The Store's errors, kInternal
// when the mission's stored field does not decode.
StatusOr<nlohmann::json> AsSeededSummary(storage::Store& store,
                                         const storage::MissionRecord& record,
                                         const Mission& mission, const storage::RunRecord* run,
                                         std::vector<storage::TelemetryRow> rows);
// Robots, dispatch, cancel and the mission event stream (over ServiceOptions::fleet).
void AddFleetRoutes(const ServiceContext& context, std::vector<Route>* routes);

// GET /docs/problems (the list) and /docs/problems/{slug}: a page per problem type
// (ProblemTypes(), api/http.h), open, so that every problem's `type` resolves.
void AddProblemRoutes(std::vector<Route>* routes);

// What a request authenticates with: the Authorization: Bearer header's token, else (no
// Authorization header at all) the furrow_session cookie's session id.
struct Credential {
  enum class Kind { kNone, kBearer, kSession };
  Kind kind = Kind::kNone;
  std::string secret;  // the token or the session id
};
Credential RequestCredential(const HttpRequest& request);

// The role a request's credential has, nullopt when it has none or it is not valid.
using CallerRole =
    std::function<StatusOr<std::optional<storage::Role>>(const HttpRequest& request)>;

// The dashboard (api/src/web_routes.cc): GET / (the page, for a request with a valid
// credential), GET and POST /login (the form; a valid token starts a session), POST /logout
// (ends it), and GET /static/{path...} (the files under options.web_dir, open). Nothing when
// web_dir is "".
void AddWebRoutes(const ServiceContext& context, CallerRole caller_role,
                  std::vector<Route>* routes);

// Browser sessions (api/src/sessions.cc). The cookie of a signed-in browser carries a random
// session id, never a token; the store keeps the id's hash, the token it belongs to and its
// expiry.
inline constexpr char kSessionCookie[] = "furrow_session";
// Starts a session of the token with `token_id`, lasting options.session_lifetime_s; returns
// its id (the cookie's value).
StatusOr<std::string> CreateSession(const ServiceContext& context, int64_t token_id);
// The role of the session with this id; nullopt when there is none (signed out, its token
// revoked) or it has expired.
StatusOr<std::optional<storage::Role>> SessionRole(const ServiceContext& context,
                                                   const std::string& session_id);
// Deletes the session; one that is already gone is no error.
Status EndSession(const ServiceContext& context, const std::string& session_id);
// The Set-Cookie value that gives the browser `session_id`, or with "" removes the cookie;
// Secure when the request came over furrowd's own TLS.
std::string SessionCookie(const ServiceOptions& options, const HttpRequest& request,
                          const std::string& session_id);
// POST, PUT, PATCH and DELETE: the methods a cross-site page must not send with the cookie.
bool ChangesState(std::string_view method);
// "" when the request comes from furrowd's own pages, else why not: Sec-Fetch-Site, when
// present, must be same-origin; without it, Origin must be furrowd's own (the request's scheme
// and Host header). A request with neither is refused too.
std::string CrossOriginReason(const HttpRequest& request);

// `bytes` random bytes from the system's CSPRNG as unpadded base64url.
StatusOr<std::string> RandomBase64Url(std::size_t bytes);

// Parses an application/x-www-form-urlencoded string (a query string or a form body) into
// *fields, the last value of a repeated key winning; false on bad percent-encoding.
bool ParseFormEncoded(std::string_view text, std::map<std::string, std::string>* fields);

// The OpenAPI 3.1 document for `routes`.
std::string BuildOpenApiDocument(const std::vector<Route>& routes);
// A route's path as an OpenAPI path template: a last "{name...}" becomes "{name}" (OpenAPI has
// no rest-of-path expression; the parameter's description says it takes the rest).
std::string OpenApiPath(const std::string& route_path);

// Helpers shared by the resource modules.
HttpResponse JsonResponse(int status, std::string body,
                          std::string_view content_type = "application/json");
// Maps a failed store call to a problem (404, 409, 507, 500).
HttpResponse StoreProblem(const Status& status, const RoutedRequest& request);
// A problem for a decoding error: 422 with the pointer.
HttpResponse InvalidProblem(const ApiError& error, const RoutedRequest& request);
// The media type of a Content-Type or Accept element, lower-cased, without parameters.
std::string MediaType(std::string_view value);
// The request's media type (Content-Type lower-cased, without parameters) when it is one of
// `allowed`; nullopt with a 415 problem naming them (and Accept-Post) otherwise.
std::optional<std::string> RequireMediaType(const RoutedRequest& request,
                                            const std::vector<std::string>& allowed,
                                            HttpResponse* problem);
// A body that did not decode: 400 for a JSON syntax error, else 422 with the pointer.
HttpResponse BodyProblem(const ApiError& error, const RoutedRequest& request);
// Parses the body as JSON after checking Content-Type against `allowed` media types (415) and
// the JSON syntax (400). On failure returns the problem in *problem.
std::optional<nlohmann::json> ReadJsonBody(const RoutedRequest& request,
                                           const std::vector<std::string>& allowed,
                                           HttpResponse* problem);
// The {id} (or {`name`}) path parameter as a positive integer; 404 problem when it is not one.
std::optional<int64_t> PathId(const RoutedRequest& request, HttpResponse* problem,
                              const std::string& name = "id");
// Pagination: page_size (1..max) and page_token (opaque) -> ListQuery; 400 problem when bad.
std::optional<storage::ListQuery> ReadPage(const ServiceContext& context,
                                           const RoutedRequest& request, HttpResponse* problem);
// The next_page_token for a page that ended at `last_id` ("" when the page was not full).
std::string NextPageToken(int64_t last_id, std::size_t rows, int page_size);
// An integer query parameter within [min, max] (or `fallback` when absent); 400 when bad.
std::optional<int64_t> QueryInteger(const RoutedRequest& request, const std::string& name,
                                    int64_t min, int64_t max, int64_t fallback,
                                    HttpResponse* problem);
// Conditional GET: sets ETag (quoted `etag`); returns 304 when If-None-Match matches.
std::optional<HttpResponse> NotModified(const RoutedRequest& request, const std::string& etag);
void SetETag(HttpResponse* response, const std::string& etag);
// Which representation the Accept header asks for among `offered` (first is the default when
// Accept is absent or */*); nullopt when none is acceptable (406).
std::optional<std::string> Negotiate(const HttpRequest& request,
                                     const std::vector<std::string>& offered);
// Reads the {id} mission; on failure returns nullopt with the problem (404 for an unknown one).
std::optional<storage::MissionRecord> ReadMission(const ServiceContext& context,
                                                  const RoutedRequest& request,
                                                  HttpResponse* problem);
// The projection of the field mission `mission_id` was planned on: "" when the field was posted
// natively (local metres only). Errors: the store's (kNotFound for an unknown mission).
StatusOr<std::string> MissionProjection(const ServiceContext& context, int64_t mission_id);
// WGS 84 (lon, lat) of local (x_m, y_m) in the frame of `projection` (UnprojectToLonLat),
// rounded to kLonLatDecimals; nullopt when `projection` is "" or the point does not project.
std::optional<std::pair<double, double>> RoundedLonLat(std::string_view projection, double x_m,
                                                       double y_m);
// The mission of the {id} path parameter and the run a request is about: the {run} path
// parameter (404 when it is not a run of that mission), else the mission's current run (none
// when it was never dispatched). nullopt with *problem on failure.
struct RunSelection {
  storage::MissionRecord mission;
  std::optional<storage::RunRecord> run;
};
std::optional<RunSelection> SelectRun(const ServiceContext& context, const RoutedRequest& request,
                                      HttpResponse* problem);
// A run as served (GET /v1/missions/{id}/runs/{run}).
nlohmann::json RunToJson(const storage::RunRecord& run);
// A mission's summary: id, name (null when the request gave none), field_id, status, robot_id,
// current_run_id, created_at, updated_at.
nlohmann::json MissionEnvelope(const storage::MissionRecord& record);
// ISO 8601 UTC with milliseconds.
std::string IsoTime(int64_t unix_ms);

}  // namespace furrow::api

namespace furrow::api {

// A POST that creates a resource, under the request's Idempotency-Key when it has one.
// `create` validates and inserts (passing the claim, or nullptr, to the Store) and returns the
// outcome, or nullopt with *problem set; `respond` renders the 201 response for a stored id.
// A key already stored with the same body replays respond(first id) marked
// Idempotent-Replayed: true; with a different body it is 422; a bad key is 400.
using CreateStep = std::function<std::optional<storage::InsertOutcome>(
    const storage::IdempotencyClaim* claim, HttpResponse* problem)>;
using RespondStep = std::function<HttpResponse(int64_t id)>;
HttpResponse IdempotentCreate(const ServiceContext& context, const RoutedRequest& request,
                              const CreateStep& create, const RespondStep& respond);

}  // namespace furrow::api
