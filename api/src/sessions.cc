// Browser sessions: the random id in the furrow_session cookie, its hash in the store, its
// expiry; and the same-origin rule that cookie-authenticated writes must pass. A page from
// another port of the same host counts as "same-site" (cookies are not isolated by port, and
// SameSite=Strict lets them through), so only "same-origin" is accepted.
#include <strings.h>

#include "routes.h"

namespace furrow::api {
namespace {

// 256 bits, as for tokens: a session id cannot be guessed either.
constexpr std::size_t kSessionIdBytes = 32;

std::string CookieAttributes(bool secure, int64_t max_age_s) {
  // HttpOnly: page scripts cannot read it; SameSite=Strict: other sites' requests do not
  // carry it; Max-Age: the browser drops it when the session ends anyway.
  std::string attributes =
      "; Path=/; Max-Age=" + std::to_string(max_age_s) + "; HttpOnly; SameSite=Strict";
  if (secure) attributes += "; Secure";
  return attributes;
}

bool EqualsIgnoringCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && strncasecmp(a.data(), b.data(), a.size()) == 0;
}

}  // namespace

StatusOr<std::string> CreateSession(const ServiceContext& context, int64_t token_id) {
  StatusOr<std::string> id = RandomBase64Url(kSessionIdBytes);
  if (!id.ok()) return id.status();
  storage::SessionRecord session;
  session.hash = Sha256Hex(*id);
  session.token_id = token_id;
  session.created_unix_ms = context.options.now_unix_ms();
  session.expires_unix_ms = session.created_unix_ms + context.options.session_lifetime_s * 1000;
  if (Status s = context.store().InsertSession(session); !s.ok()) return s;
  return id;
}

StatusOr<std::optional<storage::Role>> SessionRole(const ServiceContext& context,
                                                   const std::string& session_id) {
  StatusOr<storage::SessionRecord> session =
      context.store().FindSessionByHash(Sha256Hex(session_id));
  if (!session.ok()) {
    if (session.status().code() == StatusCode::kNotFound) return std::optional<storage::Role>();
    return session.status();
  }
  if (context.options.now_unix_ms() >= session->expires_unix_ms) {
    return std::optional<storage::Role>();
  }
  return std::optional<storage::Role>(session->role);
}

Status EndSession(const ServiceContext& context, const std::string& session_id) {
  Status status = context.store().DeleteSession(Sha256Hex(session_id));
  return status.code() == StatusCode::kNotFound ? Status::Ok() : status;
}

std::string SessionCookie(const ServiceOptions& options, const HttpRequest& request,
                          const std::string& session_id) {
  return std::string(kSessionCookie) + "=" + session_id +
         CookieAttributes(request.tls, session_id.empty() ? 0 : options.session_lifetime_s);
}

bool ChangesState(std::string_view method) {
  return method == "POST" || method == "PUT" || method == "PATCH" || method == "DELETE";
}

std::string CrossOriginReason(const HttpRequest& request) {
  // Browsers set Sec-Fetch-Site themselves (pages cannot); it also covers a proxy that
  // rewrites Host, which would defeat the Origin comparison.
  auto fetch_site = request.headers.find("sec-fetch-site");
  if (fetch_site != request.headers.end()) {
    if (fetch_site->second == "same-origin") return "";
    return "the request came from another site's page (Sec-Fetch-Site: " + fetch_site->second +
           "); with the session cookie, only furrowd's own pages may change state";
  }
  auto origin = request.headers.find("origin");
  if (origin == request.headers.end()) {
    return "a request that changes state with the session cookie needs an Origin or "
           "Sec-Fetch-Site header (send a bearer token instead of the cookie)";
  }
  const std::string own =
      std::string(request.tls ? "https://" : "http://") + std::string(request.Header("host"));
  if (!request.Header("host").empty() && EqualsIgnoringCase(origin->second, own)) return "";
  return "the request came from another origin (Origin: " + origin->second + ", furrowd is " + own +
         "); with the session cookie, only furrowd's own pages may change state";
}

}  // namespace furrow::api
