// HttpClient: a small blocking HTTP/1.1 client over POSIX sockets for tests (no Beast, so test
// files compile fast). Talks to 127.0.0.1 only.
//
// Contract: every read waits at most `timeout_s` (per response, or per raw read; times
// FURROW_TEST_TIMEOUT_SCALE, support/timeout_scale.h, except ReadUntilClose), so a test never
// hangs on a silent server.
// Request() reuses the kept-alive connection when the server kept it open and opens a new one
// otherwise (connections_opened() counts them). Responses are framed by Content-Length or
// Transfer-Encoding: chunked (the body arrives decoded), or read to the close when there is
// neither; 1xx interim responses are skipped. Request()'s responses go to
// the contract log when FURROW_CONTRACT_LOG is set (support/contract_log.h). The raw calls send
// arbitrary bytes and read whatever comes back, for malformed-request and slow-client tests.
// Failures are Status errors, never exceptions.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/status.h"

namespace furrow::testing {

using HeaderList = std::vector<std::pair<std::string, std::string>>;

struct ClientResponse {
  int status = 0;
  std::string reason;
  HeaderList headers;  // as received, in order
  std::string body;

  // The first header of that name (case-insensitive), or "" when absent.
  std::string Header(std::string_view name) const;
  bool HasHeader(std::string_view name) const;
};

class HttpClient {
 public:
  explicit HttpClient(uint16_t port, double timeout_s = 10);
  ~HttpClient();
  HttpClient(HttpClient&& other) noexcept;
  HttpClient& operator=(HttpClient&& other) noexcept;
  HttpClient(const HttpClient&) = delete;
  HttpClient& operator=(const HttpClient&) = delete;

  // Sends a request (adding Host, and Content-Length when there is a body or a method that
  // carries one) and reads its response.
  StatusOr<ClientResponse> Request(const std::string& method, const std::string& target,
                                   const HeaderList& headers = {}, const std::string& body = "");
  StatusOr<ClientResponse> Get(const std::string& target, const HeaderList& headers = {});
  StatusOr<ClientResponse> Post(const std::string& target, const std::string& body,
                                const HeaderList& headers = {{"Content-Type", "application/json"}});
  StatusOr<ClientResponse> Delete(const std::string& target, const HeaderList& headers = {});

  // Raw mode. Connect() opens a connection if none is open.
  Status Connect();
  Status SendRaw(std::string_view bytes);
  // Half-closes the connection (shutdown(SHUT_WR)): the server reads the end of the requests,
  // and the responses can still be read.
  Status ShutdownSend();
  // Reads one response from the connection (after SendRaw).
  StatusOr<ClientResponse> ReadResponse();
  // Reads until the server closes the connection or `timeout_s` passes; returns the bytes.
  std::string ReadUntilClose(double timeout_s);
  // Reads until the bytes read so far contain `marker` (true) or `timeout_s` (scaled) passes or
  // the connection closes (false). The bytes stay buffered: a later read returns them too.
  bool ReadUntilContains(std::string_view marker, double timeout_s);
  // True when the server closed (or reset) the connection within `timeout_s`; bytes that
  // arrive meanwhile are discarded.
  bool WaitForClose(double timeout_s);

  void Close();
  bool connected() const { return fd_ >= 0; }
  int connections_opened() const { return connections_opened_; }
  uint16_t port() const { return port_; }

 private:
  // Waits until the socket is readable; false on timeout.
  bool WaitReadable(double timeout_s);
  // Reads more bytes into buffer_; 0 at the peer's close, -1 on timeout or error.
  int ReadMore(double timeout_s);
  // True when the kept-alive connection was closed by the server meanwhile.
  bool PeerHasClosed();
  // The decoded body of a chunked response whose header has been read; an error when it is
  // cut short, malformed or late.
  StatusOr<std::string> ReadChunkedBody(std::chrono::steady_clock::time_point deadline);

  uint16_t port_;
  double timeout_s_;
  int fd_ = -1;
  int connections_opened_ = 0;
  std::string buffer_;            // received, not yet consumed
  std::string last_method_;       // a HEAD response has no body
  bool close_announced_ = false;  // the last response said Connection: close
};

// Bearer authorization header for `token`.
std::pair<std::string, std::string> Bearer(const std::string& token);

}  // namespace furrow::testing
