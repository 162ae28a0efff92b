// HttpServer: furrowd's HTTP/1.1 transport (Boost.Beast), behind an interface free of Beast so
// that only http_server.cc pays Beast's compile time.
//
// Contract:
//  - Start() binds host:port (port 0 picks an ephemeral port; port() tells which) and serves
//    connections on `threads` threads running one io_context. Every connection is a chain of
//    asynchronous operations on its own strand; no thread ever blocks on a socket.
//  - Per connection, requests are read and answered one at a time (pipelined requests are
//    buffered and answered in order), with keep-alive unless the request or the response asks
//    for `Connection: close`.
//  - handler->Admit()'s verdict (below) decides where a request runs. A light one is handled on the
//  I/O
//    thread that read it. A heavy one (planning, reports, whole-mission renders) goes to the
//    WorkerPool options.workers (worker_pool.h), so that however many heavy requests run, the
//    `threads` I/O threads keep accepting, reading and answering light ones; its response is
//    written back on the connection's strand. When max_queued heavy requests already wait for a
//    worker the request gets 503, when its caller already has max_per_caller heavy requests
//    waiting or running it gets 429, both problem+json with `Retry-After:
//    kHeavyRetryAfterS`. While a heavy request waits or runs, the connection is watched: when
//    the client closes it (EOF or error: a half-close counts as gone), request.cancelled is
//    set, no response is written, the connection is closed and Observe() sees status 499.
//    Bytes of a pipelined next request end the watch (they are kept for the next read).
//    handler->Observe() is called after each response has been written (or failed), including
//    the server's own error responses below (route "" for those).
//  - Each request's header goes to handler->Admit() before any byte of its body is read; a
//    refusal is written instead of reading the body (and the connection closed when a body was
//    announced), so that a client without a valid credential cannot make furrowd buffer a body;
//    a request the handler admits without a valid credential (an open route) may carry at most
//    unauthenticated_max_body_bytes (413 beyond).
//  - Parsing (RFC 9112): an HTTP/1.1 request without exactly one Host header, a
//    Transfer-Encoding other than exactly `chunked` (or in HTTP/1.0), or one together with
//    Content-Length gets 400 and the connection is closed (a proxy might frame the body
//    otherwise). Every response carries `X-Content-Type-Options: nosniff`.
//  - Limits: a header over max_header_bytes gets 431; a body over max_body_bytes gets 413
//    (announced by Content-Length or found while reading a chunked body); a request line or
//    header that is not HTTP gets 400. These are application/problem+json responses with
//    `Connection: close`, after which the connection is closed. The header must arrive whole
//    within header_timeout_s of its first byte (of the accept for a connection's first request),
//    a kept-alive connection may stay silent for idle_timeout_s (unauthenticated_idle_timeout_s
//    while none of its requests authenticated), the body must arrive within
//    body_timeout_s of the header's end and the response must be written within body_timeout_s;
//    a connection that misses a deadline is closed without a response. The write deadline is
//    what ends a client that never reads: once the socket buffers are full, the response's
//    write misses body_timeout_s and the connection is closed.
//  - Connections: at most max_connections are served at once (each one counts, idle, reading,
//    handling or streaming, until it is closed), at most max_connections_per_address of them from
//    one client address. A connection accepted beyond that gets a 503 (429 beyond the
//    per-address limit) problem+json with `Retry-After: 1` and `Connection: close` without its
//    request being read, and is closed; at most kRefusingConnections such answers are in flight at
//    once, further connections are closed at accept without one. Start() raises the process's soft
//    RLIMIT_NOFILE to cover the connections plus the store's and the link's descriptors
//    (FileDescriptorsNeeded) and fails with kInvalidArgument when the hard limit is too low.
//  - Streamed responses (api::HttpResponse::start_stream): the header goes out without
//    Content-Length and with `Connection: close`, then start_stream is called on the
//    connection's strand; the stream's bytes are queued and written in order, asynchronously.
//    A comment line ":\n\n" (an SSE heartbeat) is written every stream_heartbeat_s while no
//    other bytes are being written, so that proxies and clients see a live connection. The stream
//    ends when the producer calls Close() (after its queued bytes), when the client closes or a
//    write fails or misses body_timeout_s, when more than max_stream_queue_bytes wait (a client too
//    slow to read), or on Stop(); from then on Write() returns false and held resources are
//    released. Observe() is called once the header is written (its duration is the time to first
//    byte).
//  - Produced bodies (api::HttpResponse::body_producer): the header goes out with
//    `Transfer-Encoding: chunked` (HTTP/1.0: without a length and with `Connection: close`),
//    then the producer is called on the connection's strand for about 64 KiB of body at a time,
//    each write under body_timeout_s like any response: a client that stops reading is closed
//    when a write misses it, and the producer is dropped. kFailed ends the connection without
//    the last chunk, so the client sees a cut body. Keep-alive works as for other responses;
//    Observe() is called after the last byte.
//  - Stop() (also run by the destructor) stops accepting, closes idle connections, lets
//    requests in flight finish and be answered (with `Connection: close`) and ends open
//    streams after their queued bytes, for up to drain_timeout_s, then closes what is left
//    (which cancels heavy requests still waiting or running), waits for running Handle() calls
//    (heavy ones included) to return and joins the threads. It is idempotent and may not be
//    called from a handler.
//  - HTTPS (tls_cert_file and tls_key_file set): every connection starts with a TLS handshake
//    (TLS 1.2 or later), which must end within header_timeout_s of the accept like the first
//    header; a client that fails it (plain HTTP, an old TLS version) is closed without an
//    answer. Every timeout above then covers the TLS records too. A connection that closes after
//    a response sends close_notify and waits for the client's (at most the linger above)
//    instead of a bare half-close. Requests carry tls = true. ReloadTls() swaps the certificate
//    and key for new connections; open ones keep the ones they were accepted with.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "api/http.h"
#include "engine/status.h"
#include "server/worker_pool.h"

namespace furrow::server {

struct HttpServerOptions {
  std::string host = "127.0.0.1";  // a numeric address or a name that resolves locally
  uint16_t port = 0;               // 0: an ephemeral port
  int threads = 4;
  std::size_t max_body_bytes = 4 * 1024 * 1024;
  std::size_t max_header_bytes = 16 * 1024;  // request line and header fields together
  double header_timeout_s = 10;
  double idle_timeout_s = 60;
  double body_timeout_s = 30;
  double drain_timeout_s = 10;
  double stream_heartbeat_s = 15;
  std::size_t max_stream_queue_bytes = 4 * 1024 * 1024;
  int max_connections = 1024;
  // Connections served at once from one client address (beyond, 429 and close). Behind a
  // reverse proxy every client has the proxy's address: raise it to max_connections there.
  int max_connections_per_address = 256;
  // Connections one caller (a token, with the browser sessions signed in by it) may hold at
  // once, counted from the first request on a connection that authenticated (the handler's
  // HeaderVerdict::caller); beyond, that request gets 429 and the connection is closed.
  int max_connections_per_token = 64;
  // The idle timeout of a kept-alive connection none of whose requests carried a valid
  // credential (the handler's HeaderVerdict::authenticated); at most idle_timeout_s.
  double unauthenticated_idle_timeout_s = 10;
  // The largest body of a request without a valid credential (open routes: the login form);
  // 413 beyond, before the body is read. At most max_body_bytes.
  std::size_t unauthenticated_max_body_bytes = 64 * 1024;
  // HTTPS: PEM files of the certificate (chain, leaf first) and its private key; both empty for
  // plain HTTP.
  std::string tls_cert_file;
  std::string tls_key_file;

  // Where heavy requests run (see Admit above); not owned, must outlive the server. Null:
  // every request is handled on the I/O threads.
  WorkerPool* workers = nullptr;

  bool tls() const { return !tls_cert_file.empty(); }
};

// Loads a certificate chain and its private key as the server would serve them: kInvalidArgument
// naming the file when one cannot be read or parsed (an encrypted key too: furrowd never asks
// for a passphrase), or when the key does not match the certificate.
Status CheckTlsFiles(const std::string& cert_file, const std::string& key_file);

// The Retry-After of the 503 and 429 answers to heavy requests, in seconds.
constexpr int kHeavyRetryAfterS = 2;

// Connections beyond max_connections that may be answering their 503 at once.
constexpr int kRefusingConnections = 64;

// The file descriptors a furrowd with these options may hold: every connection (served or
// being refused), three per SQLite connection (one per I/O and worker thread, the writer and
// the telemetry writer; the database, its WAL and shm), and a reserve for the DDS link, logs and
// web files.
long FileDescriptorsNeeded(const HttpServerOptions& options);

class HttpServer {
 public:
  // Binds and starts serving; `handler` is not owned and must outlive the server. Fails with
  // kInvalidArgument on bad options and kInternal when the address cannot be bound.
  static StatusOr<std::unique_ptr<HttpServer>> Start(const HttpServerOptions& options,
                                                     api::HttpHandler* handler);
  virtual ~HttpServer() = default;

  virtual uint16_t port() const = 0;
  // The bound address, "127.0.0.1:8080" (IPv6 as "[::1]:8080").
  virtual std::string address() const = 0;
  // Reads the options' certificate and key files again: connections accepted from then on use
  // them, open ones keep theirs. On failure (as CheckTlsFiles) the old ones stay in use;
  // kInvalidArgument on a plain-HTTP server.
  virtual Status ReloadTls() = 0;
  virtual void Stop() = 0;
};

}  // namespace furrow::server
