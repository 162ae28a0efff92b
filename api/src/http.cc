#include "api/http.h"

#include <strings.h>

#include <cctype>
#include <nlohmann/json.hpp>

namespace furrow::api {
namespace {

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && strncasecmp(a.data(), b.data(), a.size()) == 0;
}

std::string Slug(std::string_view title) {
  std::string slug;
  for (char c : title) {
    slug += std::isalnum(static_cast<unsigned char>(c))
                ? static_cast<char>(std::tolower(static_cast<unsigned char>(c)))
                : '-';
  }
  return slug;
}

}  // namespace

bool HttpRequest::Cancelled() const {
  return cancelled && cancelled->load();
}

std::string_view HttpRequest::Header(std::string_view name) const {
  auto it = headers.find(std::string(name));
  return it == headers.end() ? std::string_view() : std::string_view(it->second);
}

void HttpResponse::SetHeader(std::string name, std::string value) {
  for (auto& [key, old] : headers) {
    if (EqualsIgnoreCase(key, name)) {
      old = std::move(value);
      return;
    }
  }
  headers.emplace_back(std::move(name), std::move(value));
}

std::string_view HttpResponse::Header(std::string_view name) const {
  for (const auto& [key, value] : headers) {
    if (EqualsIgnoreCase(key, name)) return value;
  }
  return {};
}

const char* ReasonPhrase(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 201:
      return "Created";
    case 202:
      return "Accepted";
    case 204:
      return "No Content";
    case 303:
      return "See Other";
    case 304:
      return "Not Modified";
    case 400:
      return "Bad Request";
    case 401:
      return "Unauthorized";
    case 403:
      return "Forbidden";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 406:
      return "Not Acceptable";
    case 408:
      return "Request Timeout";
    case 409:
      return "Conflict";
    case 411:
      return "Length Required";
    case 413:
      return "Content Too Large";
    case 415:
      return "Unsupported Media Type";
    case 422:
      return "Unprocessable Content";
    case 429:
      return "Too Many Requests";
    case 431:
      return "Request Header Fields Too Large";
    case 499:  // nginx's code for a request whose client went away before the answer
      return "Client Closed Request";
    case 500:
      return "Internal Server Error";
    case 503:
      return "Service Unavailable";
    case 507:
      return "Insufficient Storage";
    default:
      return "Unknown";
  }
}

const std::vector<ProblemType>& ProblemTypes() {
  static const auto* types = new std::vector<ProblemType>{
      {400,
       "The request is malformed: a path or query parameter that is not valid, a body that is "
       "not JSON, a bad Idempotency-Key, or bytes that are not HTTP/1.1. Fix the request; "
       "`detail` names what is wrong."},
      {401,
       "The route needs a credential and the request has none, or one that is not valid (an "
       "unknown or revoked token, an ended session). Send `Authorization: Bearer <token>`."},
      {403,
       "The credential is valid but its role is too low for the route (viewer < operator < "
       "admin), or a browser request came from another site (Origin, Sec-Fetch-Site)."},
      {404,
       "No route has this path, or the resource it names (a field, mission, token or robot) "
       "does not exist."},
      {405, "The path exists, but not with this method: the Allow header lists the methods."},
      {406,
       "The Accept header asks for no representation the route serves (missions: "
       "application/json, application/geo+json, text/csv)."},
      {408, "The request did not arrive in time; furrowd closed the connection."},
      {409,
       "The resource's state forbids the change: a field that missions use, a robot that is "
       "busy or offline, a mission that is no longer planned or active."},
      {411, "A request with a body must say its length (Content-Length)."},
      {413,
       "The body or a value in it exceeds a limit (the body size, a field's vertices); `detail` "
       "states the limit."},
      {415, "The Content-Type is not one the route reads; `detail` lists those it does."},
      {422,
       "The body is JSON but a member is not acceptable: a wrong type, a value out of its "
       "bounds, a field that cannot be planned. `pointer` (RFC 6901) names the member."},
      {429,
       "A limit per token or per client address is reached (event streams, heavy requests). "
       "Retry after the Retry-After header's seconds."},
      {431, "The request's header exceeds furrowd's limit."},
      {499,
       "The client went away before the answer: the work stopped and nothing was stored. "
       "Logged only; no client receives it."},
      {500,
       "furrowd failed (a bug, or a stored record it cannot read). The log has the details; "
       "the request changed nothing."},
      {503,
       "furrowd cannot take the request now: its heavy-request queue is full (retry after "
       "Retry-After), it is shutting down, or it runs without a fleet link."},
      {507, "The disk is full: nothing was written. Free space and retry."},
  };
  return *types;
}

std::string ProblemTypeSlug(int status) {
  return Slug(ReasonPhrase(status));
}

std::string ProblemTypeUri(int status) {
  for (const ProblemType& type : ProblemTypes()) {
    if (type.status == status) return "/docs/problems/" + ProblemTypeSlug(status);
  }
  return "about:blank";
}

HttpResponse ProblemResponse(int status, std::string_view detail, std::string_view instance,
                             std::string_view pointer) {
  const std::string title = ReasonPhrase(status);
  nlohmann::json problem = {{"type", ProblemTypeUri(status)},
                            {"title", title},
                            {"status", status},
                            {"detail", detail},
                            {"instance", instance}};
  if (!pointer.empty()) problem["pointer"] = pointer;
  HttpResponse response;
  response.status = status;
  response.SetHeader("Content-Type", "application/problem+json");
  response.body = problem.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return response;
}

}  // namespace furrow::api
