// The HTTP surface that request handlers see, independent of any socket library.
//
// Contract: the server (server/) parses the wire format, enforces the transport limits (header
// and body size, timeouts) and calls HttpHandler::Handle() once per complete request, from any
// of its worker threads at the same time; Handle() never throws and always returns a response.
// Before it reads a request's body the server calls HttpHandler::Admit() with the header alone;
// a refusal is sent instead of reading the body (and of calling Handle()).
// After the response has been written (or the write failed), the server calls Observe() with
// the time from the first byte of the request to the last byte of the response.
// Admit() also says how to run an admitted request: a heavy one runs on a bounded pool of worker
// threads apart from the I/O threads, under a per-caller limit, and its `cancelled` flag is set
// when the client goes away meanwhile (long handlers check it and stop).
// Header names are compared case-insensitively; HttpRequest stores them lower-cased.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace furrow::api {

struct HttpRequest {
  std::string method;                          // "GET", "POST", ...
  std::string target;                          // path and query, e.g. "/v1/fields?page_size=5"
  std::map<std::string, std::string> headers;  // lower-case names
  std::string body;
  std::string peer;  // "127.0.0.1:53422", for logs
  bool tls = false;  // arrived over furrowd's own HTTPS (not a TLS proxy in front of it)
  // Set by the server when the client goes away before the answer; null when it does not watch.
  std::shared_ptr<const std::atomic<bool>> cancelled;

  // True once the client has gone away: nobody reads the answer any more.
  bool Cancelled() const;
  // The header's value, or "" when absent. `name` must be lower-case.
  std::string_view Header(std::string_view name) const;
};

// The body of a streamed response (Server-Sent Events), written after the header.
class ResponseStream {
 public:
  virtual ~ResponseStream() = default;
  // Queues bytes for the client; false once the client is gone or the stream closed (the
  // producer should stop). Never blocks.
  virtual bool Write(std::string bytes) = 0;
  // Ends the body; the server closes the connection after the queued bytes.
  virtual void Close() = 0;
  // Keeps `resource` (e.g. a subscription feeding the stream) alive until the stream ends.
  virtual void Hold(std::shared_ptr<void> resource) = 0;
};

// What a body producer (HttpResponse::body_producer) says after a call.
enum class BodyStep {
  kMore,    // `chunk` holds the next bytes (perhaps none); call again
  kDone,    // `chunk` holds the last bytes (perhaps none): the body is complete
  kFailed,  // the body cannot be completed: the server ends the connection without its end
};

struct HttpResponse {
  int status = 200;
  std::vector<std::pair<std::string, std::string>> headers;  // Content-Type included
  std::string body;
  // The route template that served the request ("/v1/fields/{id}"), or "" when none matched;
  // used for logs and metrics so that ids do not explode label sets.
  std::string route;
  bool close_connection = false;
  // When set, the server writes the status line and headers without Content-Length (and with
  // Connection: close), then calls start_stream once with the stream; `body` is ignored.
  // The server ends open streams on shutdown.
  std::function<void(std::shared_ptr<ResponseStream>)> start_stream;
  // When set (and start_stream is not), the body is produced piece by piece as it is written,
  // so that a large body is never whole in memory: the server writes the header with
  // `Transfer-Encoding: chunked` (HTTP/1.0: without a length, then closes), then calls the
  // producer with an emptied `chunk` each time the previous piece has been written, on the
  // connection's strand, until it answers kDone (or kFailed, or the client goes away: the
  // producer is then dropped). Each call should be quick (tens of kilobytes): the slow part
  // of a response belongs in Handle(), which may run on a worker. `body` is ignored. A HEAD
  // request's producer is never called. Never throws.
  std::function<BodyStep(std::string& chunk)> body_producer;

  void SetHeader(std::string name, std::string value);
  std::string_view Header(std::string_view name) const;  // case-insensitive; "" when absent
};

// A problem type furrowd owns: one per status code it answers with a problem document, its
// page served at /docs/problems/<slug> (the slug: the reason phrase lower-cased with dashes).
struct ProblemType {
  int status;
  const char* when;  // when furrowd sends it and what to do, one paragraph
};
// Every problem type, in status order.
const std::vector<ProblemType>& ProblemTypes();
// "not-found" for 404.
std::string ProblemTypeSlug(int status);
// A problem's `type`: "/docs/problems/<slug>" (a path on furrowd itself, RFC 9457 allows a
// relative reference) for a status in ProblemTypes(), else "about:blank".
std::string ProblemTypeUri(int status);

// A response carrying an RFC 9457 problem document (application/problem+json):
// {"type" (ProblemTypeUri), "title" (the reason phrase), "status", "detail", "instance",
// "pointer" (when not empty)}.
HttpResponse ProblemResponse(int status, std::string_view detail, std::string_view instance,
                             std::string_view pointer = "");

// The reason phrase of a status code ("Not Found"); "Unknown" for codes not listed.
const char* ReasonPhrase(int status);

// What a handler makes of a request's header, before any byte of its body is read.
struct HeaderVerdict {
  // Set: the answer, sent without reading the body (the server closes the connection when a
  // body was announced). Unset: the server reads the body and calls Handle().
  std::optional<HttpResponse> refusal;
  // The request carries a valid credential. Without one the server applies its smaller body
  // limit, and a connection none of whose requests had one gets its shorter idle timeout.
  bool authenticated = false;
  // Whom the credential belongs to (the handler's key, e.g. a token's id; "" when unknown): a
  // connection counts against the first caller that authenticated on it, and a heavy request
  // against this caller's share of the worker pool.
  std::string caller;
  // An admitted request that is CPU-heavy (planning, reports, large renders): the server runs it
  // on its worker pool, off the I/O threads. A refused request is never heavy.
  bool heavy = false;
};

class HttpHandler {
 public:
  virtual ~HttpHandler() = default;
  // Called with the request's method, target, headers and peer (body empty); thread-safe and
  // cheap (no body, no planning); never throws. The default admits every request.
  virtual HeaderVerdict Admit(const HttpRequest& header_only) {
    (void)header_only;
    return {};
  }
  virtual HttpResponse Handle(const HttpRequest& request) = 0;
  virtual void Observe(const HttpRequest& request, const HttpResponse& response,
                       double duration_s) {
    (void)request, (void)response, (void)duration_s;
  }
};

}  // namespace furrow::api
