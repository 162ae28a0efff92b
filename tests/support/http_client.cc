#include "support/http_client.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <strings.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>

#include "support/contract_log.h"
#include "support/timeout_scale.h"

namespace furrow::testing {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsLeft(Clock::time_point deadline) {
  return std::chrono::duration<double>(deadline - Clock::now()).count();
}

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && strncasecmp(a.data(), b.data(), a.size()) == 0;
}

std::string Trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
    text.remove_suffix(1);
  }
  return std::string(text);
}

}  // namespace

std::string ClientResponse::Header(std::string_view name) const {
  for (const auto& [key, value] : headers) {
    if (EqualsIgnoreCase(key, name)) return value;
  }
  return "";
}

bool ClientResponse::HasHeader(std::string_view name) const {
  for (const auto& header : headers) {
    if (EqualsIgnoreCase(header.first, name)) return true;
  }
  return false;
}

std::pair<std::string, std::string> Bearer(const std::string& token) {
  return {"Authorization", "Bearer " + token};
}

HttpClient::HttpClient(uint16_t port, double timeout_s)
    : port_(port), timeout_s_(ScaledTimeout(timeout_s)) {}

HttpClient::~HttpClient() {
  Close();
}

HttpClient::HttpClient(HttpClient&& other) noexcept
    : port_(other.port_),
      timeout_s_(other.timeout_s_),
      fd_(other.fd_),
      connections_opened_(other.connections_opened_),
      buffer_(std::move(other.buffer_)),
      last_method_(std::move(other.last_method_)),
      close_announced_(other.close_announced_) {
  other.fd_ = -1;
}

HttpClient& HttpClient::operator=(HttpClient&& other) noexcept {
  if (this != &other) {
    Close();
    port_ = other.port_;
    timeout_s_ = other.timeout_s_;
    fd_ = other.fd_;
    connections_opened_ = other.connections_opened_;
    buffer_ = std::move(other.buffer_);
    last_method_ = std::move(other.last_method_);
    close_announced_ = other.close_announced_;
    other.fd_ = -1;
  }
  return *this;
}

void HttpClient::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  buffer_.clear();
  close_announced_ = false;
}

Status HttpClient::Connect() {
  if (fd_ >= 0) return Status::Ok();
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) return Status::Internal(std::string("socket: ") + std::strerror(errno));
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port_);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0) {
    const int error = errno;
    Close();
    return Status::Internal("connect to 127.0.0.1:" + std::to_string(port_) + ": " +
                            std::strerror(error));
  }
  const int one = 1;
  ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  ++connections_opened_;
  return Status::Ok();
}

Status HttpClient::SendRaw(std::string_view bytes) {
  if (fd_ < 0) return Status(StatusCode::kFailedPrecondition, "not connected");
  const Clock::time_point deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                        std::chrono::duration<double>(timeout_s_));
  while (!bytes.empty()) {
    pollfd poll_fd{fd_, POLLOUT, 0};
    const int wait_ms = static_cast<int>(std::max(0.0, SecondsLeft(deadline)) * 1000);
    if (::poll(&poll_fd, 1, wait_ms) <= 0) return Status::Internal("send timed out");
    const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      return Status::Internal(std::string("send: ") + std::strerror(errno));
    }
    bytes.remove_prefix(static_cast<size_t>(n));
  }
  return Status::Ok();
}

Status HttpClient::ShutdownSend() {
  if (fd_ < 0) return Status(StatusCode::kFailedPrecondition, "not connected");
  if (::shutdown(fd_, SHUT_WR) != 0) {
    return Status::Internal(std::string("shutdown: ") + std::strerror(errno));
  }
  return Status::Ok();
}

bool HttpClient::WaitReadable(double timeout_s) {
  pollfd poll_fd{fd_, POLLIN, 0};
  const int wait_ms = static_cast<int>(std::max(0.0, timeout_s) * 1000);
  return ::poll(&poll_fd, 1, wait_ms) > 0;
}

int HttpClient::ReadMore(double timeout_s) {
  if (fd_ < 0 || !WaitReadable(timeout_s)) return -1;
  char chunk[16384];
  const ssize_t n = ::recv(fd_, chunk, sizeof(chunk), 0);
  if (n < 0) return errno == ECONNRESET ? 0 : -1;
  buffer_.append(chunk, static_cast<size_t>(n));
  return static_cast<int>(n);
}

bool HttpClient::PeerHasClosed() {
  if (!WaitReadable(0)) return false;
  char byte;
  return ::recv(fd_, &byte, 1, MSG_PEEK | MSG_DONTWAIT) <= 0;
}

StatusOr<std::string> HttpClient::ReadChunkedBody(Clock::time_point deadline) {
  std::string body;
  while (true) {
    size_t line_end;
    while ((line_end = buffer_.find("\r\n")) == std::string::npos) {
      if (ReadMore(SecondsLeft(deadline)) <= 0) {
        return Status::Internal("chunked body cut short or timed out (no chunk size)");
      }
    }
    char* size_end = nullptr;
    const unsigned long size = std::strtoul(buffer_.c_str(), &size_end, 16);
    if (size_end == buffer_.c_str() || (*size_end != '\r' && *size_end != ';')) {
      return Status::Internal("bad chunk size line: " + buffer_.substr(0, line_end));
    }
    // A chunk of `size` bytes and its CRLF; the last (empty) chunk ends with an empty trailer.
    const size_t needed = line_end + 2 + size + 2;
    while (buffer_.size() < needed) {
      if (ReadMore(SecondsLeft(deadline)) <= 0) {
        return Status::Internal("chunked body cut short or timed out (in a chunk)");
      }
    }
    if (buffer_.compare(needed - 2, 2, "\r\n") != 0) {
      return Status::Internal("a chunk does not end with CRLF");
    }
    body.append(buffer_, line_end + 2, size);
    buffer_.erase(0, needed);
    if (size == 0) return body;
  }
}

StatusOr<ClientResponse> HttpClient::ReadResponse() {
  const Clock::time_point deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                        std::chrono::duration<double>(timeout_s_));
  while (true) {
    size_t header_end;
    while ((header_end = buffer_.find("\r\n\r\n")) == std::string::npos) {
      const int n = ReadMore(SecondsLeft(deadline));
      if (n == 0) return Status::Internal("connection closed before a complete response header");
      if (n < 0) return Status::Internal("timed out waiting for a response header");
    }
    ClientResponse response;
    const std::string head = buffer_.substr(0, header_end);
    buffer_.erase(0, header_end + 4);
    size_t line_end = head.find("\r\n");
    const std::string status_line = head.substr(0, line_end);
    if (status_line.rfind("HTTP/1.", 0) != 0 || status_line.size() < 12) {
      return Status::Internal("bad status line: " + status_line);
    }
    response.status = std::atoi(status_line.c_str() + 9);
    response.reason = status_line.size() > 13 ? status_line.substr(13) : "";
    while (line_end != std::string::npos) {
      const size_t start = line_end + 2;
      line_end = head.find("\r\n", start);
      const std::string line =
          head.substr(start, line_end == std::string::npos ? std::string::npos : line_end - start);
      const size_t colon = line.find(':');
      if (colon == std::string::npos) return Status::Internal("bad header line: " + line);
      response.headers.emplace_back(line.substr(0, colon), Trim(line.substr(colon + 1)));
    }
    if (response.status / 100 == 1) continue;  // 100 Continue and friends

    const bool no_body = response.status == 204 || response.status == 304 || last_method_ == "HEAD";
    if (!no_body && response.HasHeader("Transfer-Encoding")) {
      if (!EqualsIgnoreCase(response.Header("Transfer-Encoding"), "chunked")) {
        return Status::Internal("unknown Transfer-Encoding: " +
                                response.Header("Transfer-Encoding"));
      }
      StatusOr<std::string> body = ReadChunkedBody(deadline);
      if (!body.ok()) return body.status();
      response.body = std::move(body).value();
    } else if (!no_body && response.HasHeader("Content-Length")) {
      const size_t length = std::stoul(response.Header("Content-Length"));
      while (buffer_.size() < length) {
        const int n = ReadMore(SecondsLeft(deadline));
        if (n <= 0) return Status::Internal("response body cut short or timed out");
      }
      response.body = buffer_.substr(0, length);
      buffer_.erase(0, length);
    } else if (!no_body) {
      int n;
      while ((n = ReadMore(SecondsLeft(deadline))) > 0) {
      }
      if (n < 0) return Status::Internal("timed out reading a body delimited by the close");
      response.body = std::move(buffer_);
      buffer_.clear();
      Close();
    }
    // Kept open so that a test can watch the server close it; the next Request() reconnects.
    close_announced_ = EqualsIgnoreCase(response.Header("Connection"), "close");
    return response;
  }
}

StatusOr<ClientResponse> HttpClient::Request(const std::string& method, const std::string& target,
                                             const HeaderList& headers, const std::string& body) {
  if (fd_ >= 0 && (close_announced_ || PeerHasClosed())) Close();
  if (Status status = Connect(); !status.ok()) return status;
  std::string request =
      method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port_) + "\r\n";
  bool has_length = false;
  for (const auto& [name, value] : headers) {
    request += name + ": " + value + "\r\n";
    has_length = has_length || EqualsIgnoreCase(name, "Content-Length");
  }
  if (!has_length && (!body.empty() || method == "POST" || method == "PUT" || method == "PATCH")) {
    request += "Content-Length: " + std::to_string(body.size()) + "\r\n";
  }
  request += "\r\n";
  request += body;
  last_method_ = method;
  if (Status status = SendRaw(request); !status.ok()) return status;
  StatusOr<ClientResponse> response = ReadResponse();
  if (response.ok()) RecordExchange(method, target, *response);
  return response;
}

StatusOr<ClientResponse> HttpClient::Get(const std::string& target, const HeaderList& headers) {
  return Request("GET", target, headers);
}

StatusOr<ClientResponse> HttpClient::Post(const std::string& target, const std::string& body,
                                          const HeaderList& headers) {
  return Request("POST", target, headers, body);
}

StatusOr<ClientResponse> HttpClient::Delete(const std::string& target, const HeaderList& headers) {
  return Request("DELETE", target, headers);
}

std::string HttpClient::ReadUntilClose(double timeout_s) {
  // Not scaled: tests read "what comes within a moment" while the server's own timers run.
  const Clock::time_point deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                        std::chrono::duration<double>(timeout_s));
  while (ReadMore(SecondsLeft(deadline)) > 0) {
  }
  std::string bytes = std::move(buffer_);
  buffer_.clear();
  return bytes;
}

bool HttpClient::ReadUntilContains(std::string_view marker, double timeout_s) {
  const Clock::time_point deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(ScaledTimeout(timeout_s)));
  while (buffer_.find(marker) == std::string::npos) {
    if (ReadMore(SecondsLeft(deadline)) <= 0) return false;
  }
  return true;
}

bool HttpClient::WaitForClose(double timeout_s) {
  const Clock::time_point deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(ScaledTimeout(timeout_s)));
  int n;
  while ((n = ReadMore(SecondsLeft(deadline))) > 0) buffer_.clear();
  if (n == 0) Close();
  return n == 0;
}

}  // namespace furrow::testing
