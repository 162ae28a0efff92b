// The only Boost.Beast translation unit of furrowd (see http_server.h for the contract).
#include "server/http_server.h"

#include <openssl/err.h>
#include <openssl/ssl.h>
#include <openssl/x509.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <boost/asio.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <exception>
#include <functional>
#include <iterator>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

#include "server/http_request_parse.h"

namespace furrow::server {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace ssl = asio::ssl;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;
using ErrorCode = beast::error_code;

// A produced body goes out in writes of about this size: large enough to keep the socket busy,
// small enough that other connections on the I/O thread are not kept waiting.
constexpr std::size_t kProducedWriteBytes = 64 * 1024;

Clock::duration Seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

std::string FormatEndpoint(const tcp::endpoint& endpoint) {
  const asio::ip::address address = endpoint.address();
  const std::string host = address.is_v6() ? "[" + address.to_string() + "]" : address.to_string();
  return host + ":" + std::to_string(endpoint.port());
}

std::string Lower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Framing headers are the transport's business; a handler's copy would contradict ours.
bool IsFramingHeader(std::string_view name) {
  const std::string lower = Lower(name);
  return lower == "content-length" || lower == "transfer-encoding" || lower == "connection";
}

bool IsHttpParseError(const ErrorCode& ec) {
  return ec.category() == http::make_error_code(http::error::bad_method).category();
}

// A server context for TLS 1.2 and later (OpenSSL's default ciphers) with the certificate chain
// and key of these files.
StatusOr<std::shared_ptr<ssl::context>> LoadTlsContext(const std::string& cert_file,
                                                       const std::string& key_file) {
  auto context = std::make_shared<ssl::context>(ssl::context::tls_server);
  context->set_options(ssl::context::default_workarounds | ssl::context::no_sslv2 |
                       ssl::context::no_sslv3 | ssl::context::no_tlsv1 | ssl::context::no_tlsv1_1 |
                       ssl::context::single_dh_use);
  if (::SSL_CTX_set_min_proto_version(context->native_handle(), TLS1_2_VERSION) != 1) {
    return Status::Internal("OpenSSL refused TLS 1.2 as the least version");
  }
  // An encrypted key fails to load instead of prompting on the terminal.
  context->set_password_callback(
      [](std::size_t, ssl::context::password_purpose) { return std::string(); });
  ErrorCode ec;
  context->use_certificate_chain_file(cert_file, ec);
  if (ec) {
    return Status::InvalidArgument("cannot load the TLS certificate " + cert_file + ": " +
                                   ec.message());
  }
  context->use_private_key_file(key_file, ssl::context::pem, ec);
  if (ec && ERR_GET_REASON(static_cast<unsigned long>(ec.value())) == X509_R_KEY_VALUES_MISMATCH) {
    return Status::InvalidArgument("the TLS private key " + key_file +
                                   " does not match the certificate " + cert_file);
  }
  if (ec) {
    return Status::InvalidArgument("cannot load the TLS private key " + key_file + ": " +
                                   ec.message());
  }
  return context;
}

// A connection's bytes: plain TCP, or TLS over it. One type for both, chosen per call at run
// time, so that Beast's HTTP reading and writing (most of this file's compile time) are compiled
// once. Deadlines and the socket are the TCP stream's.
class ConnectionStream {
 public:
  using executor_type = beast::tcp_stream::executor_type;

  // Plain TCP when `tls_context` is null.
  ConnectionStream(tcp::socket socket, std::shared_ptr<ssl::context> tls_context)
      : tcp_(std::move(socket)), tls_context_(std::move(tls_context)) {
    if (tls_context_) tls_.emplace(tcp_, *tls_context_);
  }

  bool tls() const { return tls_.has_value(); }
  executor_type get_executor() { return tcp_.get_executor(); }
  tcp::socket& socket() { return tcp_.socket(); }
  void expires_at(Clock::time_point deadline) { tcp_.expires_at(deadline); }
  void expires_after(Clock::duration timeout) { tcp_.expires_after(timeout); }
  void expires_never() { tcp_.expires_never(); }
  void close() { tcp_.close(); }

  // The TLS side takes one buffer and one handler type: Asio's SSL operations are then compiled
  // once, not once per Beast operation (which doubled this file's compile time). An SSL stream
  // reads into and writes from the first non-empty buffer only anyway.
  template <typename Buffers, typename Handler>
  void async_read_some(const Buffers& buffers, Handler&& handler) {
    if (!tls_) return tcp_.async_read_some(buffers, std::forward<Handler>(handler));
    tls_->async_read_some(FirstBuffer<asio::mutable_buffer>(buffers),
                          Erase(std::forward<Handler>(handler)));
  }
  template <typename Buffers, typename Handler>
  void async_write_some(const Buffers& buffers, Handler&& handler) {
    if (!tls_) return tcp_.async_write_some(buffers, std::forward<Handler>(handler));
    // A response's header and body in one TLS record rather than one each (as Beast's
    // flat_stream does). One write is in flight at a time, so one buffer serves.
    const std::size_t size = asio::buffer_size(buffers);
    if (size <= kCoalesceBytes &&
        std::next(asio::buffer_sequence_begin(buffers)) != asio::buffer_sequence_end(buffers)) {
      coalesced_.resize(size);
      asio::buffer_copy(asio::buffer(coalesced_), buffers);
      return tls_->async_write_some(asio::const_buffer(asio::buffer(coalesced_)),
                                    Erase(std::forward<Handler>(handler)));
    }
    tls_->async_write_some(FirstBuffer<asio::const_buffer>(buffers),
                           Erase(std::forward<Handler>(handler)));
  }

  // TLS only: the server's handshake, and close_notify followed by the wait for the client's.
  template <typename Handler>
  void async_handshake(Handler&& handler) {
    tls_->async_handshake(ssl::stream_base::server, std::forward<Handler>(handler));
  }
  template <typename Handler>
  void async_shutdown(Handler&& handler) {
    tls_->async_shutdown(std::forward<Handler>(handler));
  }

 private:
  using IoHandler = std::function<void(ErrorCode, std::size_t)>;

  // A handler may be move-only; std::function needs a copyable one.
  template <typename Handler>
  static IoHandler Erase(Handler&& handler) {
    auto held = std::make_shared<std::decay_t<Handler>>(std::forward<Handler>(handler));
    return [held](ErrorCode ec, std::size_t bytes) { (*held)(ec, bytes); };
  }

  template <typename Buffer, typename Buffers>
  static Buffer FirstBuffer(const Buffers& buffers) {
    for (auto it = asio::buffer_sequence_begin(buffers); it != asio::buffer_sequence_end(buffers);
         ++it) {
      const Buffer buffer(*it);
      if (buffer.size() > 0) return buffer;
    }
    return Buffer();
  }

  static constexpr std::size_t kCoalesceBytes = 16 * 1024;  // a TLS record's most

  beast::tcp_stream tcp_;
  std::shared_ptr<ssl::context> tls_context_;  // outlives tls_
  std::optional<ssl::stream<beast::tcp_stream&>> tls_;
  std::string coalesced_;  // the bytes of a coalesced write in flight
};

// Raises the soft RLIMIT_NOFILE to what the options need (never lowers it): at the default soft
// limit of 1024 a full house of connections would make accept() fail with EMFILE.
Status EnsureFileLimit(const HttpServerOptions& options) {
  const rlim_t needed = static_cast<rlim_t>(FileDescriptorsNeeded(options));
  rlimit limit{};
  if (::getrlimit(RLIMIT_NOFILE, &limit) != 0) {
    return Status::Internal(std::string("getrlimit(RLIMIT_NOFILE): ") + std::strerror(errno));
  }
  if (limit.rlim_cur >= needed) return Status::Ok();
  if (limit.rlim_max < needed) {
    return Status::InvalidArgument(
        std::to_string(options.max_connections) + " connections need " + std::to_string(needed) +
        " file descriptors, but the hard limit (RLIMIT_NOFILE) is " +
        std::to_string(limit.rlim_max) +
        ": raise it (systemd LimitNOFILE=, ulimit -Hn) or lower --max-connections");
  }
  limit.rlim_cur = needed;
  if (::setrlimit(RLIMIT_NOFILE, &limit) != 0) {
    return Status::Internal(std::string("setrlimit(RLIMIT_NOFILE): ") + std::strerror(errno));
  }
  return Status::Ok();
}

// The handler's view of a request's header (shared with ParseHttpRequest): headers
// lower-cased, repeated ones joined with ", ".
void FillHeader(const http::request_header<>& header, api::HttpRequest* request) {
  request->method = std::string(header.method_string());
  request->target = std::string(header.target());
  request->headers.clear();
  for (const auto& field : header) {
    auto [it, inserted] = request->headers.emplace(Lower(field.name_string()), field.value());
    if (!inserted) it->second.append(", ").append(field.value());
  }
}

// The whole request; the body is moved out of `message`.
void FillRequest(http::request<http::string_body>& message, api::HttpRequest* request) {
  FillHeader(message, request);
  request->body = std::move(message.body());
}

std::string_view TrimSpace(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

// What makes a header Beast accepts unfit to be served (RFC 9112 3.2, 6.1, 6.3), or nullopt.
// Framing that a proxy in front might read differently is refused, not guessed at: the body
// could otherwise be taken for a second request (request smuggling).
std::optional<std::string> HeaderProblem(const http::request_header<>& header) {
  const std::size_t hosts = header.count(http::field::host);
  if (hosts > 1) return "the request has more than one Host header";
  if (hosts == 0 && header.version() >= 11) return "an HTTP/1.1 request needs a Host header";
  const std::size_t encodings = header.count(http::field::transfer_encoding);
  if (encodings == 0) return std::nullopt;
  if (header.version() < 11) return "Transfer-Encoding is not allowed in HTTP/1.0";
  if (header.count(http::field::content_length) > 0) {
    return "a request must not have both Transfer-Encoding and Content-Length";
  }
  if (encodings > 1 || Lower(TrimSpace(header[http::field::transfer_encoding])) != "chunked") {
    return "the only Transfer-Encoding furrowd accepts is \"chunked\"";
  }
  return std::nullopt;
}

// The handler's headers minus framing, plus those furrowd puts on every response.
void SetResponseHeaders(const api::HttpResponse& response, http::fields& fields) {
  for (const auto& [name, value] : response.headers) {
    if (!IsFramingHeader(name)) fields.insert(name, value);
  }
  // Browsers must not guess a type other than the declared one (JSON taken for HTML).
  fields.set("X-Content-Type-Options", "nosniff");
}

class Session;

// The producer's side of a streamed response. Write() and Close() post to the session's
// strand, so they never block; the session reports written bytes back so that a client that
// does not read cannot make the queue grow without bound.
class StreamHandle : public api::ResponseStream {
 public:
  StreamHandle(std::weak_ptr<Session> session, asio::any_io_executor executor,
               std::size_t max_queued_bytes)
      : session_(std::move(session)),
        executor_(std::move(executor)),
        max_queued_bytes_(max_queued_bytes) {}

  bool Write(std::string bytes) override;
  void Close() override;
  void Hold(std::shared_ptr<void> resource) override {
    std::unique_lock<std::mutex> lock(mu_);
    if (ended_) {
      lock.unlock();
      return;  // `resource` is dropped here, outside the lock
    }
    held_.push_back(std::move(resource));
  }

  // Session side (on the strand).
  void Written(std::size_t producer_bytes) { queued_bytes_ -= producer_bytes; }
  // Ends the stream for the producer and hands back what it held, for the caller to drop
  // outside the lock (a held subscription may wait for its running callback on destruction).
  std::vector<std::shared_ptr<void>> End() {
    open_ = false;
    std::lock_guard<std::mutex> lock(mu_);
    ended_ = true;
    // The producer may keep this handle after the server is gone, and a strand executor must
    // not outlive its io_context (its destructor locks the io_context's strand service).
    executor_ = {};
    return std::move(held_);
  }

 private:
  // Posts `f` to the session's strand unless the stream has ended.
  template <typename F>
  void Post(F f) {
    std::lock_guard<std::mutex> lock(mu_);
    if (!ended_) asio::post(executor_, std::move(f));
  }

  const std::weak_ptr<Session> session_;
  asio::any_io_executor executor_;  // guarded by mu_, empty once ended_
  const std::size_t max_queued_bytes_;
  std::atomic<bool> open_{true};
  std::atomic<std::size_t> queued_bytes_{0};
  std::mutex mu_;
  bool ended_ = false;                       // guarded by mu_
  std::vector<std::shared_ptr<void>> held_;  // guarded by mu_
};

// The state shared by the acceptor and the sessions.
class Core {
 public:
  Core(const HttpServerOptions& options, api::HttpHandler* handler)
      : options(options), handler(handler) {}

  // What becomes of a new connection from `address`: served, answered 429 (its address is at
  // max_connections_per_address) or 503 (over max_connections), or closed at once (the
  // refusals are at their limit too). Counted until Unregister().
  enum class Admission { kServe, kRefuseAddress, kRefuseFull, kDrop };
  Admission Admit(const std::string& address) {
    std::lock_guard<std::mutex> lock(mu_);
    const bool address_full = served_by_address_[address] >= options.max_connections_per_address;
    if (!address_full && served_ < options.max_connections) {
      ++served_;
      ++served_by_address_[address];
      return Admission::kServe;
    }
    if (served_by_address_[address] == 0) served_by_address_.erase(address);
    if (refusing_ < kRefusingConnections) {
      ++refusing_;
      return address_full ? Admission::kRefuseAddress : Admission::kRefuseFull;
    }
    return Admission::kDrop;
  }

  // Counts a connection against `caller`; false (nothing counted) when the caller already holds
  // max_connections_per_token. Each true is matched by one ReleaseCaller().
  bool HoldForCaller(const std::string& caller) {
    std::lock_guard<std::mutex> lock(mu_);
    int& held = held_by_caller_[caller];
    if (held >= options.max_connections_per_token) return false;
    ++held;
    return true;
  }
  void ReleaseCaller(const std::string& caller) {
    std::lock_guard<std::mutex> lock(mu_);
    if (--held_by_caller_[caller] <= 0) held_by_caller_.erase(caller);
  }

  void Register(uint64_t id, std::weak_ptr<Session> session) {
    std::lock_guard<std::mutex> lock(mu_);
    sessions_.emplace(id, std::move(session));
  }
  void Unregister(uint64_t id, bool refused, const std::string& address) {
    std::lock_guard<std::mutex> lock(mu_);
    sessions_.erase(id);
    if (refused) {
      --refusing_;
    } else {
      --served_;
      if (--served_by_address_[address] <= 0) served_by_address_.erase(address);
    }
    if (sessions_.empty()) sessions_empty_.notify_all();
  }
  std::vector<std::shared_ptr<Session>> LiveSessions() {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<std::shared_ptr<Session>> live;
    for (auto& [id, weak] : sessions_) {
      if (auto session = weak.lock()) live.push_back(std::move(session));
    }
    return live;
  }
  // Heavy jobs taken by the pool and not yet returned (their response posted).
  void HeavyStarted() {
    std::lock_guard<std::mutex> lock(mu_);
    ++heavy_in_flight_;
  }
  void HeavyReturned() {
    std::lock_guard<std::mutex> lock(mu_);
    if (--heavy_in_flight_ == 0) heavy_done_.notify_all();
  }
  // After it, no job posts to the io_context any more.
  void WaitForHeavyJobs() {
    std::unique_lock<std::mutex> lock(mu_);
    heavy_done_.wait(lock, [this] { return heavy_in_flight_ == 0; });
  }

  // True when every session ended within `timeout`.
  bool WaitForNoSessions(Clock::duration timeout) {
    std::unique_lock<std::mutex> lock(mu_);
    return sessions_empty_.wait_for(lock, timeout, [this] { return sessions_.empty(); });
  }

  // handler->Handle(), which promises not to throw; if it does, the calling thread survives.
  api::HttpResponse Handle(const api::HttpRequest& request) {
    try {
      return handler->Handle(request);
    } catch (const std::exception& e) {
      return api::ProblemResponse(500, std::string("unexpected error: ") + e.what(),
                                  request.target);
    }
  }

  const HttpServerOptions options;
  api::HttpHandler* const handler;
  std::atomic<bool> stopping{false};
  std::atomic<uint64_t> next_session_id{1};

 private:
  std::mutex mu_;
  std::condition_variable sessions_empty_;
  std::unordered_map<uint64_t, std::weak_ptr<Session>> sessions_;
  int served_ = 0;  // connections admitted to be served, guarded by mu_
  std::unordered_map<std::string, int> served_by_address_;  // guarded by mu_
  std::unordered_map<std::string, int> held_by_caller_;     // guarded by mu_
  int refusing_ = 0;  // connections answering their 503, guarded by mu_
  std::condition_variable heavy_done_;
  int heavy_in_flight_ = 0;  // guarded by mu_
};

// One connection: a loop of wait-for-bytes, read header, read body, handle, write, all on the
// connection's strand.
class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(Core& core, tcp::socket socket, std::shared_ptr<ssl::context> tls_context, uint64_t id,
          Core::Admission admission, std::string address)
      : core_(core),
        id_(id),
        admission_(admission),
        address_(std::move(address)),
        stream_(std::move(socket), std::move(tls_context)) {
    ErrorCode ec;
    const tcp::endpoint remote = stream_.socket().remote_endpoint(ec);
    peer_ = ec ? "unknown" : FormatEndpoint(remote);
    // Responses are written whole; Nagle would only delay the last segment.
    stream_.socket().set_option(tcp::no_delay(true), ec);
  }
  ~Session() {
    ReleaseStream();
    if (!caller_.empty()) core_.ReleaseCaller(caller_);
    core_.Unregister(id_, admission_ != Core::Admission::kServe, address_);
  }

  void Start() {
    asio::dispatch(stream_.get_executor(), [self = shared_from_this()] {
      self->Handshake([self] {
        if (self->admission_ != Core::Admission::kServe) return self->Refuse();
        self->WaitForRequest(self->accepted_ + Seconds(self->core_.options.header_timeout_s));
      });
    });
  }

  // Closes the connection if it is waiting for a request; requests in progress finish first.
  void OnServerStop() {
    asio::post(stream_.get_executor(), [self = shared_from_this()] {
      if (self->state_ == State::kIdle) self->Close();
      if (self->state_ == State::kStreaming) self->EndStream();
    });
  }

  // Streamed responses (on the strand). Producer bytes are appended to pending_; one write is
  // in flight at a time.
  void QueueStreamBytes(std::string bytes) {
    if (state_ != State::kStreaming || stream_ending_) {
      if (handle_) handle_->Written(bytes.size());
      return;
    }
    pending_producer_bytes_ += bytes.size();
    pending_.append(bytes);
    if (!writing_) WriteNextChunk();
  }

  // Ends the stream after the queued bytes.
  void EndStream() {
    if (state_ != State::kStreaming || stream_ending_) return;
    stream_ending_ = true;
    if (!writing_) WriteNextChunk();
  }

  // Ends the stream now: the client is gone, too slow, or a write failed.
  void AbortStream() {
    if (state_ != State::kStreaming) return;
    ReleaseStream();
    Close();
  }

  void ForceClose() {
    asio::post(stream_.get_executor(), [self = shared_from_this()] { self->Close(); });
  }

 private:
  enum class State {
    kIdle,
    kReadingHeader,
    kReadingBody,
    kHandling,
    kWriting,
    kStreaming,
    kClosing
  };

  // The TLS handshake, due with the first request's header; `then` runs once it succeeded.
  void Handshake(std::function<void()> then) {
    if (!stream_.tls()) return then();
    stream_.expires_at(accepted_ + Seconds(core_.options.header_timeout_s));
    stream_.async_handshake([self = shared_from_this(), then = std::move(then)](ErrorCode ec) {
      if (ec) return self->Close();
      then();
    });
  }

  // TLS's orderly end instead of a half-close: close_notify, then the client's close_notify (or
  // its close) is awaited for a moment while its other bytes are discarded, so that it reads our
  // last bytes whole and can tell the end of a streamed body from a cut.
  void CloseNotify() {
    state_ = State::kClosing;
    stream_.expires_after(Seconds(std::min(1.0, core_.options.header_timeout_s)));
    stream_.async_shutdown([self = shared_from_this()](ErrorCode) { self->Close(); });
  }

  // Waits for the first byte of the next request (unless pipelined bytes are buffered).
  void WaitForRequest(Clock::time_point first_byte_deadline) {
    if (core_.stopping) return Close();
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(core_.options.max_header_bytes));
    body_limit_bytes_ = core_.options.max_body_bytes;
    parser_->body_limit(body_limit_bytes_);
    if (buffer_.size() > 0) {
      request_start_ = Clock::now();
      return ReadHeader(request_start_ + Seconds(core_.options.header_timeout_s));
    }
    state_ = State::kIdle;
    stream_.expires_at(first_byte_deadline);
    // For the first request the header deadline counts from the accept, not the first byte.
    const bool first_request = requests_ == 0;
    stream_.async_read_some(buffer_.prepare(4096), [self = shared_from_this(), first_request,
                                                    first_byte_deadline](ErrorCode ec,
                                                                         std::size_t n) {
      if (ec) return self->Close();
      self->buffer_.commit(n);
      self->request_start_ = Clock::now();
      self->ReadHeader(first_request
                           ? first_byte_deadline
                           : self->request_start_ + Seconds(self->core_.options.header_timeout_s));
    });
  }

  void ReadHeader(Clock::time_point deadline) {
    state_ = State::kReadingHeader;
    stream_.expires_at(deadline);
    http::async_read_header(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](ErrorCode ec, std::size_t) { self->OnHeader(ec); });
  }

  void OnHeader(ErrorCode ec) {
    if (ec) return OnReadError(ec);
    ++requests_;
    const auto& message = parser_->get();
    if (std::optional<std::string> problem = HeaderProblem(message)) return Reject(400, *problem);
    if (AnswerAtHeader()) return;
    if (parser_->is_done()) return Dispatch();
    const bool expects_continue =
        Lower(message[http::field::expect]) == "100-continue" && message.version() == 11;
    state_ = State::kReadingBody;
    stream_.expires_after(Seconds(core_.options.body_timeout_s));
    if (!expects_continue) return ReadBody();
    static const std::string kContinue = "HTTP/1.1 100 Continue\r\n\r\n";
    asio::async_write(stream_, asio::buffer(kContinue),
                      [self = shared_from_this()](ErrorCode write_ec, std::size_t) {
                        if (write_ec) return self->Close();
                        self->ReadBody();
                      });
  }

  // The first caller that authenticates on this connection holds it (counted once); false when
  // that caller already holds its limit of connections.
  bool HoldForCaller(const std::string& caller) {
    if (caller.empty() || !caller_.empty()) return true;
    if (!core_.HoldForCaller(caller)) return false;
    caller_ = caller;
    return true;
  }

  // Asks the handler about the header; true when it refused the request, whose answer is then
  // being written (without reading the body).
  bool AnswerAtHeader() {
    const auto& message = parser_->get();
    api::HttpRequest header_only = BaseRequest();
    FillHeader(message, &header_only);
    api::HeaderVerdict verdict;
    try {
      verdict = core_.handler->Admit(header_only);
    } catch (const std::exception& e) {
      verdict.refusal = api::ProblemResponse(500, std::string("unexpected error: ") + e.what(),
                                             header_only.target);
    }
    authenticated_ = authenticated_ || verdict.authenticated;
    request_heavy_ = verdict.heavy;
    request_caller_ = verdict.caller;
    if (!verdict.refusal && !HoldForCaller(verdict.caller)) {
      verdict.refusal = api::ProblemResponse(
          429,
          "one token may hold at most " + std::to_string(core_.options.max_connections_per_token) +
              " connections at once (its browser sessions included); close one or retry later",
          header_only.target);
      verdict.refusal->SetHeader("Retry-After", "1");
      verdict.refusal->close_connection = true;
    }
    if (!verdict.refusal && !verdict.authenticated) {
      // Open routes take small bodies (the login form): a client without a token gets no more.
      body_limit_bytes_ =
          std::min(core_.options.max_body_bytes, core_.options.unauthenticated_max_body_bytes);
      parser_->body_limit(body_limit_bytes_);  // for a chunked body; Content-Length is here
      const auto announced = parser_->content_length();
      if (announced && *announced > body_limit_bytes_) {
        RejectBodyOverLimit();
        return true;
      }
    }
    if (!verdict.refusal) return false;
    // An unread body would be taken for the next request.
    if (!parser_->is_done() || !message.keep_alive()) verdict.refusal->close_connection = true;
    state_ = State::kHandling;
    Write(std::move(header_only), std::move(*verdict.refusal), message.version());
    return true;
  }

  void ReadBody() {
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](ErrorCode ec, std::size_t) {
                       if (ec) return self->OnReadError(ec);
                       self->Dispatch();
                     });
  }

  void OnReadError(const ErrorCode& ec) {
    if (ec == http::error::header_limit) {
      return Reject(431, "the request header exceeds the limit of " +
                             std::to_string(core_.options.max_header_bytes) + " bytes");
    }
    if (ec == http::error::body_limit) return RejectBodyOverLimit();
    // A message cut short by the peer or by a deadline gets no answer: nobody waits for it.
    if (IsHttpParseError(ec) && ec != http::error::end_of_stream &&
        ec != http::error::partial_message) {
      return Reject(400, "the request is not valid HTTP/1.1: " + ec.message());
    }
    Close();
  }

  void RejectBodyOverLimit() {
    Reject(413, "the request body exceeds the limit of " + std::to_string(body_limit_bytes_) +
                    " bytes" +
                    (body_limit_bytes_ < core_.options.max_body_bytes
                         ? " for a request without a valid token"
                         : ""));
  }

  // Answers a request the transport refused, then closes the connection.
  void Reject(int status, const std::string& detail) {
    const auto& message = parser_->get();
    api::HttpRequest request = BaseRequest();
    request.method = std::string(message.method_string());
    request.target = std::string(message.target());
    api::HttpResponse response = api::ProblemResponse(status, detail, request.target);
    response.close_connection = true;
    Write(std::move(request), std::move(response), 11);
  }

  // Over a connection limit: answered before any request is read, then closed.
  void Refuse() {
    request_start_ = Clock::now();
    api::HttpResponse response =
        admission_ == Core::Admission::kRefuseAddress
            ? api::ProblemResponse(429,
                                   "furrowd serves at most " +
                                       std::to_string(core_.options.max_connections_per_address) +
                                       " connections from one address at once; retry later",
                                   "")
            : api::ProblemResponse(503,
                                   "furrowd serves at most " +
                                       std::to_string(core_.options.max_connections) +
                                       " connections at once; retry later",
                                   "");
    response.SetHeader("Retry-After", "1");
    response.close_connection = true;
    Write(BaseRequest(), std::move(response), 11);
  }

  api::HttpRequest BaseRequest() const {
    api::HttpRequest request;
    request.peer = peer_;
    request.tls = stream_.tls();
    return request;
  }

  void Dispatch() {
    state_ = State::kHandling;
    auto message = parser_->release();
    api::HttpRequest request = BaseRequest();
    FillRequest(message, &request);
    request_keep_alive_ = message.keep_alive();
    request_version_ = message.version();
    if (request_heavy_ && core_.options.workers) {
      return DispatchHeavy(std::move(request), request_caller_);
    }
    api::HttpResponse response = core_.Handle(request);
    Answer(std::move(request), std::move(response));
  }

  // Writes the handler's response; the connection closes after it when either side asks.
  void Answer(api::HttpRequest request, api::HttpResponse response) {
    if (!request_keep_alive_ || Lower(response.Header("connection")) == "close") {
      response.close_connection = true;
    }
    Write(std::move(request), std::move(response), request_version_);
  }

  // Hands a heavy request to the worker pool, or answers 503/429 at once when it is full.
  void DispatchHeavy(api::HttpRequest request, const std::string& caller) {
    auto cancelled = std::make_shared<std::atomic<bool>>(false);
    request.cancelled = cancelled;
    auto heavy = std::make_shared<api::HttpRequest>(std::move(request));
    // The job's continuation gives its session to the strand: the worker thread must not hold
    // the last reference once the server may be gone (after HeavyReturned()).
    WorkerPool::Job job = [self = shared_from_this(), heavy]() mutable {
      auto response = std::make_shared<api::HttpResponse>(self->core_.Handle(*heavy));
      return std::function<void()>([self = std::move(self), response]() mutable {
        Core& core = self->core_;
        {  // a strand executor must not outlive its io_context either
          auto executor = self->stream_.get_executor();
          asio::post(executor, [self = std::move(self), response] {
            self->OnHeavyHandled(std::move(*response));
          });
        }
        core.HeavyReturned();
      });
    };
    core_.HeavyStarted();
    const WorkerPool::Admission admission = core_.options.workers->Submit(caller, std::move(job));
    if (admission == WorkerPool::Admission::kTaken) {
      heavy_request_ = std::move(heavy);
      cancelled_ = std::move(cancelled);
      return WatchClient();
    }
    core_.HeavyReturned();
    api::HttpResponse refusal = Refusal(admission, heavy->target);
    Answer(std::move(*heavy), std::move(refusal));
  }

  // The answer to a heavy request the pool did not take: 503 or 429, with Retry-After.
  api::HttpResponse Refusal(WorkerPool::Admission admission, const std::string& target) const {
    const WorkerPoolOptions& limits = core_.options.workers->options();
    api::HttpResponse response;
    if (admission == WorkerPool::Admission::kCallerBusy) {
      response = api::ProblemResponse(
          429,
          "this token already has " + std::to_string(limits.max_per_caller) +
              " heavy requests (planning, reports, mission renders) waiting or running; retry "
              "when one has finished",
          target);
    } else if (admission == WorkerPool::Admission::kQueueFull) {
      response = api::ProblemResponse(503,
                                      "furrowd is busy: " + std::to_string(limits.max_queued) +
                                          " heavy requests already wait for one of its " +
                                          std::to_string(limits.threads) + " workers; retry later",
                                      target);
    } else {
      response = api::ProblemResponse(503, "furrowd is shutting down", target);
    }
    response.SetHeader("Retry-After", std::to_string(kHeavyRetryAfterS));
    return response;
  }

  // While a heavy request waits or runs: a read that ends when the client closes (cancelling the
  // work) or sends the next request's first bytes (kept for the parser), or that we cancel
  // once the response is ready.
  void WatchClient() {
    watching_ = true;
    stream_.expires_never();
    stream_.async_read_some(buffer_.prepare(4096),
                            [self = shared_from_this()](ErrorCode ec, std::size_t n) {
                              self->watching_ = false;
                              if (!ec) {
                                self->buffer_.commit(n);
                              } else if (ec != asio::error::operation_aborted) {
                                self->cancelled_->store(true);
                              }
                              if (self->heavy_response_) self->FinishHeavy();
                            });
  }

  void OnHeavyHandled(api::HttpResponse response) {
    heavy_response_ = std::move(response);
    if (!watching_) return FinishHeavy();
    ErrorCode ec;
    beast::get_lowest_layer(stream_).socket().cancel(ec);  // the watch's end calls FinishHeavy
  }

  void FinishHeavy() {
    api::HttpRequest request = std::move(*heavy_request_);
    api::HttpResponse response = std::move(*heavy_response_);
    heavy_request_.reset();
    heavy_response_.reset();
    const bool client_gone = cancelled_->load();
    cancelled_.reset();
    if (!client_gone && state_ != State::kClosing) {
      return Answer(std::move(request), std::move(response));
    }
    // Nobody reads an answer: none is written, and the log and metrics say 499.
    response.status = 499;
    const double duration_s = std::chrono::duration<double>(Clock::now() - request_start_).count();
    core_.handler->Observe(request, response, duration_s);
    Close();
  }

  void Write(api::HttpRequest request, api::HttpResponse response, unsigned version) {
    state_ = State::kWriting;
    request_ = std::move(request);
    response_ = std::move(response);
    if (response_.start_stream) return WriteStreamHeader(version);
    const int status_class = response_.status / 100;
    const bool has_body = status_class != 1 && response_.status != 204 && response_.status != 304;
    if (response_.body_producer && has_body) return WriteProducedHeader(version);
    keep_alive_ = !response_.close_connection && !core_.stopping;

    reply_ = {};
    reply_.version(version);
    reply_.result(static_cast<unsigned>(response_.status));
    reply_.reason(api::ReasonPhrase(response_.status));
    SetResponseHeaders(response_, reply_);
    reply_.keep_alive(keep_alive_);
    if (has_body) {
      // A HEAD response announces the body's length but carries no body.
      reply_.content_length(response_.body.size());
      if (request_.method != "HEAD") {
        reply_.body() = {response_.body.data(), response_.body.size()};
      }
    }
    stream_.expires_after(Seconds(core_.options.body_timeout_s));
    http::async_write(stream_, reply_, [self = shared_from_this()](ErrorCode ec, std::size_t) {
      self->OnWritten(ec);
    });
  }

  void OnWritten(ErrorCode ec) {
    const double duration_s = std::chrono::duration<double>(Clock::now() - request_start_).count();
    core_.handler->Observe(request_, response_, duration_s);
    request_ = {};
    response_ = {};
    reply_ = {};
    if (ec) return Close();
    if (!keep_alive_ || core_.stopping) return LingeringClose();
    const double idle_timeout_s =
        authenticated_
            ? core_.options.idle_timeout_s
            : std::min(core_.options.idle_timeout_s, core_.options.unauthenticated_idle_timeout_s);
    WaitForRequest(Clock::now() + Seconds(idle_timeout_s));
  }

  // The header of a response whose body a producer makes as it is written: chunked in
  // HTTP/1.1 (the connection stays open), delimited by the close in HTTP/1.0.
  void WriteProducedHeader(unsigned version) {
    chunked_ = version >= 11;
    keep_alive_ = chunked_ && !response_.close_connection && !core_.stopping;
    http::response<http::empty_body> head;
    head.version(version);
    head.result(static_cast<unsigned>(response_.status));
    head.reason(api::ReasonPhrase(response_.status));
    SetResponseHeaders(response_, head);
    head.keep_alive(keep_alive_);
    if (chunked_) head.chunked(true);
    std::ostringstream text;
    text << head.base();
    in_flight_ = text.str();
    producer_ = std::move(response_.body_producer);
    if (request_.method == "HEAD") producer_ = nullptr;
    WriteProduced();
  }

  // Writes in_flight_ topped up with the producer's next pieces (about kProducedWriteBytes at a
  // time, so that other connections' work interleaves), each written under the write deadline.
  void WriteProduced() {
    api::BodyStep step = producer_ ? api::BodyStep::kMore : api::BodyStep::kDone;
    while (step == api::BodyStep::kMore && in_flight_.size() < kProducedWriteBytes) {
      produced_.clear();
      step = producer_(produced_);
      if (step == api::BodyStep::kFailed) break;
      if (!produced_.empty()) AppendProduced(produced_);
    }
    if (step == api::BodyStep::kDone) {
      producer_ = nullptr;
      if (chunked_ && request_.method != "HEAD") in_flight_ += "0\r\n\r\n";
    }
    const bool failed = step == api::BodyStep::kFailed;
    if (failed) producer_ = nullptr;
    stream_.expires_after(Seconds(core_.options.body_timeout_s));
    asio::async_write(stream_, asio::buffer(in_flight_),
                      [self = shared_from_this(), step, failed](ErrorCode ec, std::size_t) {
                        self->in_flight_.clear();
                        // A cut body must not look complete: no last chunk, and the connection
                        // closes.
                        if (failed) self->keep_alive_ = false;
                        if (ec || step != api::BodyStep::kMore) {
                          self->producer_ = nullptr;
                          return self->OnWritten(failed ? asio::error::operation_aborted : ec);
                        }
                        self->WriteProduced();
                      });
  }

  void AppendProduced(const std::string& bytes) {
    if (chunked_) {
      char size[24];
      std::snprintf(size, sizeof size, "%zx\r\n", bytes.size());
      in_flight_ += size;
    }
    in_flight_ += bytes;
    if (chunked_) in_flight_ += "\r\n";
  }

  // The header of a streamed response: no Content-Length, the body ends with the connection.
  void WriteStreamHeader(unsigned version) {
    keep_alive_ = false;
    http::response<http::empty_body> head;
    head.version(version);
    head.result(static_cast<unsigned>(response_.status));
    head.reason(api::ReasonPhrase(response_.status));
    SetResponseHeaders(response_, head);
    head.set(http::field::connection, "close");
    std::ostringstream text;
    text << head.base();
    in_flight_ = text.str();
    stream_.expires_after(Seconds(core_.options.body_timeout_s));
    asio::async_write(stream_, asio::buffer(in_flight_),
                      [self = shared_from_this()](ErrorCode ec, std::size_t) {
                        self->OnStreamHeaderWritten(ec);
                      });
  }

  void OnStreamHeaderWritten(ErrorCode ec) {
    const double duration_s = std::chrono::duration<double>(Clock::now() - request_start_).count();
    core_.handler->Observe(request_, response_, duration_s);
    auto start = std::move(response_.start_stream);
    const bool head_only = request_.method == "HEAD";
    request_ = {};
    response_ = {};
    in_flight_.clear();
    if (ec) return Close();
    if (head_only) return LingeringClose();
    state_ = State::kStreaming;
    handle_ = std::make_shared<StreamHandle>(weak_from_this(), stream_.get_executor(),
                                             core_.options.max_stream_queue_bytes);
    heartbeat_.emplace(stream_.get_executor());
    // The peer watch is a read that never times out; writes set their own deadline.
    stream_.expires_never();
    WatchPeer();
    ArmHeartbeat();
    start(handle_);
    if (core_.stopping) EndStream();
  }

  // Reads (and discards) while streaming, to learn at once when the client goes away.
  void WatchPeer() {
    buffer_.clear();
    stream_.async_read_some(buffer_.prepare(4096),
                            [self = shared_from_this()](ErrorCode ec, std::size_t) {
                              if (!ec) return self->WatchPeer();
                              if (self->stream_ending_) return self->Close();
                              self->AbortStream();
                            });
  }

  void ArmHeartbeat() {
    heartbeat_->expires_after(Seconds(core_.options.stream_heartbeat_s));
    heartbeat_->async_wait([self = shared_from_this()](ErrorCode ec) {
      if (ec || self->state_ != State::kStreaming || self->stream_ending_) return;
      if (!self->writing_ && self->pending_.empty()) self->StartStreamWrite(":\n\n", 0);
      self->ArmHeartbeat();
    });
  }

  void WriteNextChunk() {
    if (state_ != State::kStreaming) return;
    if (!pending_.empty()) {
      std::string chunk = std::move(pending_);
      pending_.clear();
      return StartStreamWrite(std::move(chunk), std::exchange(pending_producer_bytes_, 0));
    }
    if (stream_ending_) FinishStream();
  }

  void StartStreamWrite(std::string bytes, std::size_t producer_bytes) {
    writing_ = true;
    in_flight_ = std::move(bytes);
    stream_.expires_after(Seconds(core_.options.body_timeout_s));
    asio::async_write(stream_, asio::buffer(in_flight_),
                      [self = shared_from_this(), producer_bytes](ErrorCode ec, std::size_t) {
                        self->writing_ = false;
                        if (self->handle_) self->handle_->Written(producer_bytes);
                        if (ec) return self->AbortStream();
                        self->WriteNextChunk();
                      });
  }

  // Every byte is out: half-close, and close when the client does (the peer watch sees it) or
  // after a moment.
  void FinishStream() {
    ReleaseStream();
    if (stream_.tls()) return CloseNotify();
    ErrorCode ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    if (ec) return Close();
    heartbeat_->cancel();
    heartbeat_->expires_after(Seconds(std::min(1.0, core_.options.header_timeout_s)));
    heartbeat_->async_wait([self = shared_from_this()](ErrorCode timer_ec) {
      if (!timer_ec) self->Close();
    });
  }

  // Tells the producer the stream is over and drops what it held.
  void ReleaseStream() {
    stream_ending_ = true;
    if (!handle_) return;
    std::vector<std::shared_ptr<void>> held = handle_->End();
    held.clear();
  }

  // Half-closes and discards what the client still sends for a moment, so that the client
  // reads our last response instead of a reset caused by its unread bytes.
  void LingeringClose() {
    if (stream_.tls()) return CloseNotify();
    state_ = State::kClosing;
    ErrorCode ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    if (ec) return Close();
    stream_.expires_after(Seconds(std::min(1.0, core_.options.header_timeout_s)));
    Discard();
  }

  void Discard() {
    buffer_.clear();
    stream_.async_read_some(buffer_.prepare(4096),
                            [self = shared_from_this()](ErrorCode ec, std::size_t) {
                              if (ec) return self->Close();
                              self->Discard();
                            });
  }

  void Close() {
    state_ = State::kClosing;
    if (cancelled_) cancelled_->store(true);  // a heavy request in progress stops
    ErrorCode ec;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
    stream_.close();
    if (heartbeat_) heartbeat_->cancel();
  }

  Core& core_;
  const uint64_t id_;
  const Core::Admission admission_;  // a refusal: answer 429 or 503 and close
  const std::string address_;        // the client's address, without the port
  const Clock::time_point accepted_ = Clock::now();
  ConnectionStream stream_;
  std::string peer_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  State state_ = State::kIdle;
  int64_t requests_ = 0;
  bool authenticated_ = false;        // a request on this connection carried a valid credential
  std::string caller_;                // who holds this connection (Core::HoldForCaller), or ""
  std::size_t body_limit_bytes_ = 0;  // the current request's
  Clock::time_point request_start_;
  api::HttpRequest request_;
  api::HttpResponse response_;  // owns the bytes that reply_ points to
  http::response<http::span_body<const char>> reply_;
  bool keep_alive_ = true;
  // Streamed responses.
  std::shared_ptr<StreamHandle> handle_;
  std::optional<asio::steady_timer> heartbeat_;  // heartbeats, then the linger after the end
  std::string pending_;                          // producer bytes not yet written
  std::size_t pending_producer_bytes_ = 0;
  std::string in_flight_;  // the bytes of the write in progress
  // A produced body (api::HttpResponse::body_producer): the producer until it is done, its last
  // piece, and whether the pieces go out as chunks.
  std::function<api::BodyStep(std::string&)> producer_;
  std::string produced_;
  bool chunked_ = false;
  bool writing_ = false;
  bool stream_ending_ = false;  // no more producer bytes are taken
  // The request being handled.
  bool request_keep_alive_ = true;
  // The header verdict's: whether the request runs on the worker pool, and whose share it uses.
  bool request_heavy_ = false;
  std::string request_caller_;
  unsigned request_version_ = 11;
  // A heavy request on the worker pool: its request and cancellation flag (shared with the
  // job), the response once the job is done, and whether the client watch is pending.
  std::shared_ptr<api::HttpRequest> heavy_request_;
  std::shared_ptr<std::atomic<bool>> cancelled_;
  std::optional<api::HttpResponse> heavy_response_;
  bool watching_ = false;
};

bool StreamHandle::Write(std::string bytes) {
  if (!open_) return false;
  const std::size_t size = bytes.size();
  if (queued_bytes_.fetch_add(size) + size > max_queued_bytes_) {
    open_ = false;
    Post([weak = session_] {
      if (auto session = weak.lock()) session->AbortStream();
    });
    return false;
  }
  Post([weak = session_, bytes = std::move(bytes)]() mutable {
    if (auto session = weak.lock()) session->QueueStreamBytes(std::move(bytes));
  });
  return true;
}

void StreamHandle::Close() {
  if (!open_.exchange(false)) return;
  Post([weak = session_] {
    if (auto session = weak.lock()) session->EndStream();
  });
}

class BeastHttpServer : public HttpServer {
 public:
  BeastHttpServer(const HttpServerOptions& options, api::HttpHandler* handler)
      : core_(options, handler),
        work_(asio::make_work_guard(io_)),
        acceptor_(asio::make_strand(io_)),
        retry_timer_(acceptor_.get_executor()) {}

  ~BeastHttpServer() override { Stop(); }

  Status Listen() {
    const HttpServerOptions& o = core_.options;
    if (o.threads < 1) return Status::InvalidArgument("threads must be at least 1");
    if (o.max_connections < 1) return Status::InvalidArgument("max_connections must be at least 1");
    if (o.tls_cert_file.empty() != o.tls_key_file.empty()) {
      return Status::InvalidArgument("HTTPS needs both a certificate and a key file");
    }
    if (o.tls()) {
      if (Status status = ReloadTls(); !status.ok()) return status;
    }
    if (Status status = EnsureFileLimit(o); !status.ok()) return status;
    ErrorCode ec;
    tcp::resolver resolver(io_);
    auto results = resolver.resolve(o.host, std::to_string(o.port),
                                    tcp::resolver::numeric_service | tcp::resolver::passive, ec);
    if (ec || results.empty()) {
      return Status::InvalidArgument("cannot resolve listen host '" + o.host +
                                     "': " + ec.message());
    }
    const tcp::endpoint endpoint = results.begin()->endpoint();
    const std::string where = FormatEndpoint(endpoint);
    if (acceptor_.open(endpoint.protocol(), ec); ec) {
      return Status::Internal("cannot open a socket for " + where + ": " + ec.message());
    }
    acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
    if (acceptor_.bind(endpoint, ec); ec) {
      return Status::Internal("cannot bind " + where + ": " + ec.message());
    }
    if (acceptor_.listen(asio::socket_base::max_listen_connections, ec); ec) {
      return Status::Internal("cannot listen on " + where + ": " + ec.message());
    }
    bound_ = acceptor_.local_endpoint(ec);
    Accept();
    for (int i = 0; i < o.threads; ++i) threads_.emplace_back([this] { io_.run(); });
    return Status::Ok();
  }

  uint16_t port() const override { return bound_.port(); }
  std::string address() const override { return FormatEndpoint(bound_); }

  Status ReloadTls() override {
    const HttpServerOptions& o = core_.options;
    if (!o.tls()) return Status::InvalidArgument("the server speaks plain HTTP: no TLS to reload");
    auto context = LoadTlsContext(o.tls_cert_file, o.tls_key_file);
    if (!context.ok()) return context.status();
    std::lock_guard<std::mutex> lock(tls_mu_);
    tls_context_ = std::move(*context);
    return Status::Ok();
  }

  void Stop() override {
    std::lock_guard<std::mutex> lock(stop_mu_);
    if (stopped_) return;
    stopped_ = true;
    core_.stopping = true;
    asio::post(acceptor_.get_executor(), [this] {
      ErrorCode ec;
      acceptor_.close(ec);
      retry_timer_.cancel();
    });
    for (auto& session : core_.LiveSessions()) session->OnServerStop();
    if (!core_.WaitForNoSessions(Seconds(core_.options.drain_timeout_s))) {
      for (auto& session : core_.LiveSessions()) session->ForceClose();
      // Closing completes every pending operation at once; only a running Handle() can delay
      // a session's end, and handlers return in bounded time.
      core_.WaitForNoSessions(Seconds(core_.options.drain_timeout_s));
    }
    core_.WaitForHeavyJobs();  // closed above, their requests are cancelled
    work_.reset();
    io_.stop();
    for (auto& thread : threads_) thread.join();
    threads_.clear();
    // The posted close may not have run when no session kept the threads busy.
    ErrorCode ec;
    acceptor_.close(ec);
  }

 private:
  void Accept() {
    acceptor_.async_accept(asio::make_strand(io_), [this](ErrorCode ec, tcp::socket socket) {
      if (core_.stopping) return;
      if (ec) {
        // Out of file descriptors and the like: retry soon rather than spin.
        retry_timer_.expires_after(std::chrono::milliseconds(100));
        retry_timer_.async_wait([this](ErrorCode timer_ec) {
          if (!timer_ec && !core_.stopping) Accept();
        });
        return;
      }
      ErrorCode endpoint_ec;
      const tcp::endpoint remote = socket.remote_endpoint(endpoint_ec);
      std::string address = endpoint_ec ? "unknown" : remote.address().to_string();
      const Core::Admission admission = core_.Admit(address);
      if (admission == Core::Admission::kDrop) {
        ErrorCode close_ec;
        socket.close(close_ec);
        return Accept();
      }
      const uint64_t id = core_.next_session_id++;
      auto session = std::make_shared<Session>(core_, std::move(socket), TlsContext(), id,
                                               admission, std::move(address));
      core_.Register(id, session);
      session->Start();
      Accept();
    });
  }

  // The context new connections get; null for plain HTTP.
  std::shared_ptr<ssl::context> TlsContext() {
    std::lock_guard<std::mutex> lock(tls_mu_);
    return tls_context_;
  }

  // Declared first so that sessions still held by io_'s pending handlers can unregister
  // while io_ is destroyed.
  Core core_;
  asio::io_context io_;
  asio::executor_work_guard<asio::io_context::executor_type> work_;
  tcp::acceptor acceptor_;
  asio::steady_timer retry_timer_;
  tcp::endpoint bound_;
  std::vector<std::thread> threads_;
  std::mutex stop_mu_;
  bool stopped_ = false;
  std::mutex tls_mu_;
  std::shared_ptr<ssl::context> tls_context_;  // guarded by tls_mu_; null for plain HTTP
};

}  // namespace

long FileDescriptorsNeeded(const HttpServerOptions& options) {
  constexpr long kReserve = 256;  // DDS sockets and shared memory, logs, web files, slack
  return static_cast<long>(options.max_connections) + kRefusingConnections +
         3L * (options.threads + (options.workers ? options.workers->options().threads : 0) + 2) +
         kReserve;
}

Status CheckTlsFiles(const std::string& cert_file, const std::string& key_file) {
  return LoadTlsContext(cert_file, key_file).status();
}

StatusOr<ParsedHttpRequest> ParseHttpRequest(std::string_view bytes,
                                             const HttpServerOptions& options) {
  http::request_parser<http::string_body> parser;
  parser.header_limit(static_cast<std::uint32_t>(options.max_header_bytes));
  parser.body_limit(options.max_body_bytes);
  parser.eager(true);
  // Beast's put_eof() completes a parser that has seen nothing: an empty message, not a request.
  if (bytes.empty()) return Status::InvalidArgument("the request is not valid HTTP/1.1: empty");
  ErrorCode ec;
  std::size_t used = 0;
  while (!parser.is_done()) {
    const std::size_t n = parser.put(asio::buffer(bytes.data() + used, bytes.size() - used), ec);
    used += n;
    if (ec == http::error::need_more) ec = {};
    if (ec) break;
    if (n == 0 || used == bytes.size()) {  // the bytes end here, as if the peer closed
      if (!parser.is_done()) parser.put_eof(ec);
      break;
    }
  }
  if (ec == http::error::header_limit || ec == http::error::body_limit) {
    return Status::OutOfRange("the request exceeds a limit: " + ec.message());
  }
  if (ec || !parser.is_done()) {
    return Status::InvalidArgument("the request is not valid HTTP/1.1: " +
                                   (ec ? ec.message() : std::string("incomplete")));
  }
  if (std::optional<std::string> problem = HeaderProblem(parser.get())) {
    return Status::InvalidArgument("the request is not valid HTTP/1.1: " + *problem);
  }
  auto message = parser.release();
  ParsedHttpRequest parsed;
  FillRequest(message, &parsed.request);
  parsed.keep_alive = message.keep_alive();
  parsed.version = message.version();
  return parsed;
}

StatusOr<std::unique_ptr<HttpServer>> HttpServer::Start(const HttpServerOptions& options,
                                                        api::HttpHandler* handler) {
  if (handler == nullptr) return Status::InvalidArgument("HttpServer needs a handler");
  auto server = std::make_unique<BeastHttpServer>(options, handler);
  if (Status status = server->Listen(); !status.ok()) return status;
  return std::unique_ptr<HttpServer>(std::move(server));
}

}  // namespace furrow::server
