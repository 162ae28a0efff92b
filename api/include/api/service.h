// Service: furrowd's request handlers — routing, authentication, validation and the resources
// of the v1 API — over a Store. It knows nothing of sockets: the server hands it parsed
// requests (api/http.h).
//
// Contract: Admit() and Handle() are thread-safe and never throw; Admit() refuses at the header
// what the header alone decides (no route, a bad path, a missing or invalid credential, too low
// a role), with the problem Handle() would answer; Handle() re-checks it all. Every error is an
// application/problem+json response with the right 4xx/5xx status. Writes are single Store
// transactions, so a failed request leaves nothing half-written. The routes, their roles and
// their documentation live in one table (see OpenApiDocument()). Event streams are limited per
// token and per client address (429 with Retry-After beyond), and revoking a token ends the
// streams it opened.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "api/fleet.h"
#include "api/http.h"
#include "engine/field.h"
#include "engine/status.h"
#include "storage/store.h"

namespace furrow::api {

struct ServiceOptions {
  // Not owned; must outlive the service. Null only for a service whose OpenApiDocument() alone
  // is read (`furrowd openapi`): its handlers and MetricsText() need the store.
  storage::Store* store = nullptr;
  // Robots, dispatch, cancel and live events; not owned. Null: those routes answer 503.
  Fleet* fleet = nullptr;
  FieldLimits field_limits;
  int default_page_size = 50;
  int max_page_size = 500;
  int max_telemetry_limit = 100000;  // rows per telemetry read
  // The dashboard's files (index.html, login.html, assets), served at /, /login and /static/;
  // "" serves no dashboard.
  std::string web_dir;
  // A browser session (signing in at /login) lasts this long; furrowd sets it from
  // --session-lifetime-s (server/config.cc holds the default). At 0 a session ends at once.
  int64_t session_lifetime_s = 0;
  // The wall clock that ages sessions (they outlive restarts, so not a steady clock).
  storage::UnixMsClock now_unix_ms = storage::SystemUnixMsClock();
  // Open event streams one token, and one client address, may hold at once; beyond, 429.
  int max_streams_per_token = 16;
  int max_streams_per_address = 32;
  // More Prometheus text for /metrics (furrowd's worker pool); empty: none.
  std::function<std::string()> extra_metrics;
};

class Service : public HttpHandler {
 public:
  // The Prometheus text served at /metrics.
  virtual std::string MetricsText() const = 0;
  // The OpenAPI 3 document served at /v1/openapi.json.
  virtual std::string OpenApiDocument() const = 0;
};

std::unique_ptr<Service> NewService(const ServiceOptions& options);

// A new random bearer token ("fw_" + 43 base64url characters) with `role`, stored as its hash.
StatusOr<std::string> CreateToken(storage::Store& store, storage::Role role,
                                  const std::string& name);

// On a database without tokens, creates an admin token and writes it to `token_path` (mode
// 0600, replacing any old file) through a fresh `token_path`.tmp: a file or symbolic link found
// there is removed, never written through. Returns true when it created one.
StatusOr<bool> EnsureAdminToken(storage::Store& store, const std::string& token_path);

// Hex SHA-256 of `text`.
std::string Sha256Hex(std::string_view text);

}  // namespace furrow::api
