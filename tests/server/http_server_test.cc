// The transport (server/http_server.h) in-process, on an ephemeral loopback port, with a small
// test handler and the real blocking client: limits, timeouts, keep-alive, graceful stop.
#include "server/http_server.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "support/http_client.h"

namespace furrow::server {
namespace {

using furrow::testing::HttpClient;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// /echo returns the body; /slow sleeps 300 ms; /close asks for Connection: close; /peer
// returns the peer address; /headers returns the request's headers as JSON; /guarded is
// refused at the header (401) without `X-Key: ok`, which is the credential.
class TestHandler : public api::HttpHandler {
 public:
  api::HeaderVerdict Admit(const api::HttpRequest& header_only) override {
    api::HeaderVerdict verdict;
    verdict.authenticated = header_only.Header("x-key") == "ok";
    if (verdict.authenticated) verdict.caller = std::string(header_only.Header("x-caller"));
    if (header_only.target == "/guarded" && !verdict.authenticated) {
      verdict.refusal = api::ProblemResponse(401, "no key", header_only.target);
    }
    return verdict;
  }

  api::HttpResponse Handle(const api::HttpRequest& request) override {
    api::HttpResponse response;
    response.SetHeader("Content-Type", "text/plain");
    const std::string path = request.target.substr(0, request.target.find('?'));
    if (path == "/slow") {
      {
        std::lock_guard<std::mutex> lock(mu_);
        ++slow_started_;
      }
      changed_.notify_all();
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
    }
    if (path == "/close") response.close_connection = true;
    if (path == "/peer") response.body = request.peer;
    if (path == "/echo") response.body = request.body;
    if (path == "/headers") response.body = nlohmann::json(request.headers).dump();
    if (path == "/nothing") response.status = 204;
    response.route = path == "/echo" ? "/echo" : "";
    return response;
  }

  void Observe(const api::HttpRequest& request, const api::HttpResponse& response,
               double duration_s) override {
    std::lock_guard<std::mutex> lock(mu_);
    observed_.push_back(
        {request.method, request.target, response.route, response.status, duration_s});
    changed_.notify_all();
  }

  struct Observation {
    std::string method, target, route;
    int status;
    double duration_s;
  };
  std::vector<Observation> WaitForObservations(size_t count) {
    std::unique_lock<std::mutex> lock(mu_);
    changed_.wait_for(lock, std::chrono::seconds(5), [&] { return observed_.size() >= count; });
    return observed_;
  }
  void WaitForSlowRequest() {
    std::unique_lock<std::mutex> lock(mu_);
    changed_.wait_for(lock, std::chrono::seconds(5), [&] { return slow_started_ > 0; });
  }

 private:
  std::mutex mu_;
  std::condition_variable changed_;
  std::vector<Observation> observed_;
  int slow_started_ = 0;
};

class HttpServerTest : public ::testing::Test {
 protected:
  void StartServer() {
    auto server = HttpServer::Start(options_, &handler_);
    ASSERT_TRUE(server.ok()) << server.status().ToString();
    server_ = std::move(*server);
  }
  HttpClient Client() { return HttpClient(server_->port(), 5); }

  HttpServerOptions options_ = [] {
    HttpServerOptions o;
    o.threads = 4;
    o.max_body_bytes = 1024;
    o.max_header_bytes = 2048;
    o.header_timeout_s = 1;
    o.idle_timeout_s = 0.5;
    o.body_timeout_s = 1;
    o.drain_timeout_s = 3;
    return o;
  }();
  TestHandler handler_;
  std::unique_ptr<HttpServer> server_;
};

TEST_F(HttpServerTest, BindsAnEphemeralPortAndReportsIt) {
  StartServer();
  EXPECT_NE(server_->port(), 0);
  EXPECT_EQ(server_->address(), "127.0.0.1:" + std::to_string(server_->port()));
}

TEST_F(HttpServerTest, RefusesAnAddressThatCannotBeBound) {
  StartServer();
  options_.port = server_->port();
  options_.host = "127.0.0.1";
  auto second = HttpServer::Start(options_, &handler_);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.status().message().find("cannot bind"), std::string::npos);
}

TEST_F(HttpServerTest, KeepAliveReusesOneConnection) {
  StartServer();
  HttpClient client = Client();
  std::string first_peer;
  for (int i = 0; i < 3; ++i) {
    auto response = client.Get("/peer");
    ASSERT_TRUE(response.ok()) << response.status().ToString();
    EXPECT_EQ(response->status, 200);
    EXPECT_FALSE(response->HasHeader("Connection"));  // HTTP/1.1 default: keep-alive
    if (i == 0) first_peer = response->body;
    EXPECT_EQ(response->body, first_peer);  // the server saw the same client port each time
  }
  EXPECT_EQ(client.connections_opened(), 1);
}

TEST_F(HttpServerTest, HeadersReachTheHandlerLowerCasedWithBody) {
  StartServer();
  HttpClient client = Client();
  auto response = client.Request("POST", "/headers", {{"X-Custom-Thing", "Value 1"}}, "abc");
  ASSERT_TRUE(response.ok()) << response.status().ToString();
  const auto headers = nlohmann::json::parse(response->body);
  EXPECT_EQ(headers.value("x-custom-thing", ""), "Value 1");
  EXPECT_EQ(headers.value("content-length", ""), "3");
  auto echo = client.Post("/echo", "hello body");
  ASSERT_TRUE(echo.ok());
  EXPECT_EQ(echo->body, "hello body");
  EXPECT_EQ(echo->Header("Content-Length"), "10");
}

TEST_F(HttpServerTest, ResponseConnectionCloseClosesTheConnection) {
  StartServer();
  HttpClient client = Client();
  auto response = client.Get("/close");
  ASSERT_TRUE(response.ok());
  EXPECT_EQ(response->Header("Connection"), "close");
  EXPECT_TRUE(client.WaitForClose(3));
}

TEST_F(HttpServerTest, RequestConnectionCloseIsHonoured) {
  StartServer();
  HttpClient client = Client();
  auto response = client.Get("/echo", {{"Connection", "close"}});
  ASSERT_TRUE(response.ok());
  EXPECT_EQ(response->Header("Connection"), "close");
  EXPECT_TRUE(client.WaitForClose(3));
}

TEST_F(HttpServerTest, NoContentHasNoBodyAndKeepsTheConnection) {
  StartServer();
  HttpClient client = Client();
  auto response = client.Get("/nothing");
  ASSERT_TRUE(response.ok());
  EXPECT_EQ(response->status, 204);
  EXPECT_FALSE(response->HasHeader("Content-Length"));
  auto next = client.Get("/echo");
  ASSERT_TRUE(next.ok());
  EXPECT_EQ(next->status, 200);
  EXPECT_EQ(client.connections_opened(), 1);
}

TEST_F(HttpServerTest, PipelinedRequestsAreAnsweredInOrder) {
  StartServer();
  HttpClient client = Client();
  ASSERT_TRUE(client.Connect().ok());
  ASSERT_TRUE(client
                  .SendRaw("POST /echo HTTP/1.1\r\nHost: x\r\nContent-Length: 3\r\n\r\none"
                           "POST /echo HTTP/1.1\r\nHost: x\r\nContent-Length: 3\r\n\r\ntwo")
                  .ok());
  auto first = client.ReadResponse();
  auto second = client.ReadResponse();
  ASSERT_TRUE(first.ok() && second.ok());
  EXPECT_EQ(first->body, "one");
  EXPECT_EQ(second->body, "two");
}

TEST_F(HttpServerTest, BodyOverTheLimitGets413ProblemAndClose) {
  StartServer();
  HttpClient client = Client();
  auto response = client.Post("/echo", std::string(2000, 'x'));
  ASSERT_TRUE(response.ok()) << response.status().ToString();
  EXPECT_EQ(response->status, 413);
  EXPECT_EQ(response->Header("Content-Type"), "application/problem+json");
  EXPECT_EQ(response->Header("Connection"), "close");
  EXPECT_EQ(nlohmann::json::parse(response->body).value("status", 0), 413);
  EXPECT_TRUE(client.WaitForClose(3));
  // A body at the limit is fine.
  HttpClient other = Client();
  auto at_limit = other.Post("/echo", std::string(1024, 'y'));
  ASSERT_TRUE(at_limit.ok());
  EXPECT_EQ(at_limit->status, 200);
  EXPECT_EQ(at_limit->body.size(), 1024u);
}

TEST_F(HttpServerTest, ChunkedBodyOverTheLimitGets413) {
  StartServer();
  HttpClient client = Client();
  ASSERT_TRUE(client.Connect().ok());
  std::string request = "POST /echo HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n";
  for (int i = 0; i < 3; ++i) request += "200\r\n" + std::string(512, 'z') + "\r\n";
  request += "0\r\n\r\n";
  ASSERT_TRUE(client.SendRaw(request).ok());
  auto response = client.ReadResponse();
  ASSERT_TRUE(response.ok()) << response.status().ToString();
  EXPECT_EQ(response->status, 413);
}

TEST_F(HttpServerTest, OversizedHeaderGets431) {
  StartServer();
  HttpClient client = Client();
  auto response = client.Get("/echo", {{"X-Big", std::string(4000, 'h')}});
  ASSERT_TRUE(response.ok()) << response.status().ToString();
  EXPECT_EQ(response->status, 431);
  EXPECT_EQ(response->Header("Content-Type"), "application/problem+json");
  EXPECT_TRUE(client.WaitForClose(3));
}

TEST_F(HttpServerTest, NonHttpRequestLineGets400ProblemAndClose) {
  StartServer();
  for (const std::string& garbage :
       {std::string("HELLO THERE\r\n\r\n"), std::string("GET / SPDY/3\r\n\r\n"),
        std::string("\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03\r\n\r\n", 16)}) {
    HttpClient client = Client();
    ASSERT_TRUE(client.Connect().ok());
    ASSERT_TRUE(client.SendRaw(garbage).ok());
    auto response = client.ReadResponse();
    ASSERT_TRUE(response.ok()) << response.status().ToString();
    EXPECT_EQ(response->status, 400);
    EXPECT_EQ(response->Header("Content-Type"), "application/problem+json");
    EXPECT_EQ(response->Header("Connection"), "close");
    const auto problem = nlohmann::json::parse(response->body);
    EXPECT_EQ(problem.value("title", ""), "Bad Request");
    EXPECT_TRUE(client.WaitForClose(3));
  }
  // The server still serves.
  HttpClient client = Client();
  auto response = client.Get("/echo");
  ASSERT_TRUE(response.ok());
  EXPECT_EQ(response->status, 200);
}

TEST_F(HttpServerTest, BadHeaderLineGets400) {
  StartServer();
  HttpClient client = Client();
  ASSERT_TRUE(client.Connect().ok());
  ASSERT_TRUE(client.SendRaw("GET / HTTP/1.1\r\nHost: x\r\nno colon here\r\n\r\n").ok());
  auto response = client.ReadResponse();
  ASSERT_TRUE(response.ok()) << response.status().ToString();
  EXPECT_EQ(response->status, 400);
  EXPECT_TRUE(client.WaitForClose(3));
}

TEST_F(HttpServerTest, SlowlorisIsDisconnectedWhileOthersAreServed) {
  options_.threads = 1;  // the slow client must not hold the only worker
  StartServer();
  HttpClient slow = Client();
  ASSERT_TRUE(slow.Connect().ok());
  ASSERT_TRUE(slow.SendRaw("GET /echo HTTP/1.1\r\n").ok());
  const Clock::time_point start = Clock::now();
  bool closed = false;
  int served = 0;
  // One header byte every 0.5 s, for at most 6 s; meanwhile another client gets answers.
  const std::string header = "X-Slow: aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa";
  for (size_t i = 0; i < header.size() && SecondsSince(start) < 6; ++i) {
    HttpClient other = Client();
    auto response = other.Get("/echo");
    if (response.ok() && response->status == 200) ++served;
    if (!slow.SendRaw(header.substr(i, 1)).ok() || slow.WaitForClose(0.5)) {
      closed = true;
      break;
    }
  }
  EXPECT_TRUE(closed) << "the slow client was still connected after " << SecondsSince(start)
                      << " s";
  EXPECT_GE(SecondsSince(start), 0.9);  // not before the header timeout (1 s)
  EXPECT_GE(served, 1);
}

TEST_F(HttpServerTest, SilentNewConnectionIsClosedAfterTheHeaderTimeout) {
  StartServer();
  HttpClient client = Client();
  ASSERT_TRUE(client.Connect().ok());
  EXPECT_TRUE(client.WaitForClose(4));
}

TEST_F(HttpServerTest, IdleKeptAliveConnectionIsClosedAfterTheIdleTimeout) {
  StartServer();
  HttpClient client = Client();
  auto response = client.Get("/echo");
  ASSERT_TRUE(response.ok());
  const Clock::time_point start = Clock::now();
  EXPECT_TRUE(client.WaitForClose(4));
  EXPECT_GE(SecondsSince(start), 0.4);  // the idle timeout is 0.5 s
}

TEST_F(HttpServerTest, SlowBodyIsCutAtTheBodyTimeout) {
  StartServer();
  HttpClient client = Client();
  ASSERT_TRUE(client.Connect().ok());
  ASSERT_TRUE(
      client.SendRaw("POST /echo HTTP/1.1\r\nHost: x\r\nContent-Length: 10\r\n\r\nab").ok());
  EXPECT_TRUE(client.WaitForClose(4));
}

TEST_F(HttpServerTest, ExpectContinueGetsAnInterimResponse) {
  StartServer();
  HttpClient client = Client();
  ASSERT_TRUE(client.Connect().ok());
  ASSERT_TRUE(client
                  .SendRaw("POST /echo HTTP/1.1\r\nHost: x\r\nContent-Length: 4\r\n"
                           "Expect: 100-continue\r\n\r\n")
                  .ok());
  const std::string interim = client.ReadUntilClose(0.5);
  EXPECT_EQ(interim, "HTTP/1.1 100 Continue\r\n\r\n");
  ASSERT_TRUE(client.SendRaw("data").ok());
  auto response = client.ReadResponse();
  ASSERT_TRUE(response.ok()) << response.status().ToString();
  EXPECT_EQ(response->body, "data");
}

TEST_F(HttpServerTest, ObserveGetsRouteStatusAndDuration) {
  StartServer();
  HttpClient client = Client();
  ASSERT_TRUE(client.Post("/echo?x=1", "abc").ok());
  ASSERT_TRUE(client.Post("/echo", std::string(5000, 'x')).ok());  // 413 from the transport
  const auto observed = handler_.WaitForObservations(2);
  ASSERT_EQ(observed.size(), 2u);
  EXPECT_EQ(observed[0].method, "POST");
  EXPECT_EQ(observed[0].target, "/echo?x=1");
  EXPECT_EQ(observed[0].route, "/echo");
  EXPECT_EQ(observed[0].status, 200);
  EXPECT_GT(observed[0].duration_s, 0);
  EXPECT_EQ(observed[1].status, 413);
  EXPECT_EQ(observed[1].route, "");
}

TEST_F(HttpServerTest, GracefulStopLetsTheSlowRequestFinish) {
  StartServer();
  HttpClient idle = Client();
  ASSERT_TRUE(idle.Get("/echo").ok());  // kept alive, then idle
  std::atomic<int> slow_status{0};
  std::thread slow([&] {
    HttpClient client = Client();
    auto response = client.Get("/slow");
    slow_status = response.ok() ? response->status : -1;
  });
  handler_.WaitForSlowRequest();
  server_->Stop();
  slow.join();
  EXPECT_EQ(slow_status, 200);
  EXPECT_TRUE(idle.WaitForClose(1));
  HttpClient late = Client();
  EXPECT_FALSE(late.Connect().ok());  // no longer accepting
}

TEST_F(HttpServerTest, StopIsIdempotent) {
  StartServer();
  server_->Stop();
  server_->Stop();
  server_.reset();
}

// Sends `bytes` on a new connection and reads one response.
StatusOr<furrow::testing::ClientResponse> RawExchange(HttpClient& client,
                                                      const std::string& bytes) {
  if (Status status = client.Connect(); !status.ok()) return status;
  if (Status status = client.SendRaw(bytes); !status.ok()) return status;
  return client.ReadResponse();
}

TEST_F(HttpServerTest, RequestRefusedAtTheHeaderIsAnsweredBeforeItsBodyIsSent) {
  StartServer();
  HttpClient client = Client();
  // The body is announced but never sent: only an answer at the header can come back.
  auto response = RawExchange(client,
                              "POST /guarded HTTP/1.1\r\nHost: x\r\nContent-Length: 1000\r\n"
                              "Expect: 100-continue\r\n\r\n");
  ASSERT_TRUE(response.ok()) << response.status().ToString();
  EXPECT_EQ(response->status, 401);
  EXPECT_EQ(response->Header("Content-Type"), "application/problem+json");
  // The unread body must not be taken for the next request.
  EXPECT_EQ(response->Header("Connection"), "close");
  EXPECT_TRUE(client.WaitForClose(3));
  const auto observed = handler_.WaitForObservations(1);
  ASSERT_EQ(observed.size(), 1u);
  EXPECT_EQ(observed[0].status, 401);

  // Without a body the connection stays; with the credential the body is read and handled.
  HttpClient kept = Client();
  auto refused = kept.Get("/guarded");
  ASSERT_TRUE(refused.ok());
  EXPECT_EQ(refused->status, 401);
  auto admitted = kept.Request("POST", "/guarded", {{"X-Key", "ok"}}, "abc");
  ASSERT_TRUE(admitted.ok()) << admitted.status().ToString();
  EXPECT_EQ(admitted->status, 200);
  EXPECT_EQ(kept.connections_opened(), 1);
}

TEST_F(HttpServerTest, BodyWithoutACredentialHasTheSmallerLimit) {
  options_.unauthenticated_max_body_bytes = 100;
  StartServer();
  HttpClient client = Client();
  // Announced, never sent: the 413 comes from the header.
  auto response =
      RawExchange(client, "POST /echo HTTP/1.1\r\nHost: x\r\nContent-Length: 101\r\n\r\n");
  ASSERT_TRUE(response.ok()) << response.status().ToString();
  EXPECT_EQ(response->status, 413);
  EXPECT_NE(response->body.find("100 bytes for a request without a valid token"), std::string::npos)
      << response->body;
  EXPECT_TRUE(client.WaitForClose(3));
  HttpClient chunked = Client();
  auto too_long = RawExchange(chunked,
                              "POST /echo HTTP/1.1\r\nHost: x\r\n"
                              "Transfer-Encoding: chunked\r\n\r\n65\r\n" +
                                  std::string(101, 'c') + "\r\n0\r\n\r\n");
  ASSERT_TRUE(too_long.ok());
  EXPECT_EQ(too_long->status, 413);
  HttpClient small = Client();
  auto within = small.Post("/echo", std::string(100, 's'));
  ASSERT_TRUE(within.ok());
  EXPECT_EQ(within->status, 200);
  auto with_key = small.Request("POST", "/echo", {{"X-Key", "ok"}}, std::string(1000, 'k'));
  ASSERT_TRUE(with_key.ok());
  EXPECT_EQ(with_key->status, 200);
  EXPECT_EQ(with_key->body.size(), 1000u);
}

TEST_F(HttpServerTest, ConnectionThatNeverAuthenticatedGetsTheShorterIdleTimeout) {
  options_.idle_timeout_s = 30;
  options_.unauthenticated_idle_timeout_s = 0.5;
  StartServer();
  HttpClient anonymous = Client();
  HttpClient authenticated = Client();
  ASSERT_TRUE(anonymous.Get("/echo").ok());
  ASSERT_TRUE(authenticated.Get("/echo", {{"X-Key", "ok"}}).ok());
  ASSERT_TRUE(authenticated.Get("/echo").ok());  // once authenticated, it stays so
  const Clock::time_point start = Clock::now();
  EXPECT_TRUE(anonymous.WaitForClose(5));
  EXPECT_GE(SecondsSince(start), 0.4);
  EXPECT_FALSE(authenticated.WaitForClose(1.5));
  auto still = authenticated.Get("/echo");
  ASSERT_TRUE(still.ok());
  EXPECT_EQ(authenticated.connections_opened(), 1);
}

TEST_F(HttpServerTest, ConnectionsBeyondTheLimitOfOneAddressGet429) {
  options_.max_connections_per_address = 3;
  options_.idle_timeout_s = 30;
  options_.unauthenticated_idle_timeout_s = 30;
  StartServer();
  std::vector<HttpClient> open;
  for (int i = 0; i < 3; ++i) {
    open.push_back(Client());
    auto response = open.back().Get("/echo");
    ASSERT_TRUE(response.ok()) << i;
    EXPECT_EQ(response->status, 200) << i;
  }
  HttpClient extra = Client();
  auto refused = extra.Get("/echo");
  ASSERT_TRUE(refused.ok()) << refused.status().ToString();
  EXPECT_EQ(refused->status, 429);
  EXPECT_EQ(refused->Header("Retry-After"), "1");
  EXPECT_EQ(refused->Header("Connection"), "close");
  EXPECT_NE(refused->body.find("at most 3 connections from one address"), std::string::npos)
      << refused->body;
  EXPECT_TRUE(extra.WaitForClose(3));
  // A slot freed is taken again.
  open.pop_back();
  bool served = false;
  for (int attempt = 0; attempt < 50 && !served; ++attempt) {
    HttpClient next = Client();
    auto response = next.Get("/echo");
    served = response.ok() && response->status == 200;
    if (!served) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(served);
}

// One caller's connections beyond max_connections_per_token: 429 and the close; another caller
// and the caller's own open connections are still served; a connection closed frees its slot.
TEST_F(HttpServerTest, ConnectionsBeyondTheLimitOfOneTokenGet429) {
  options_.max_connections_per_token = 2;
  StartServer();
  const furrow::testing::HeaderList alice = {{"X-Key", "ok"}, {"X-Caller", "alice"}};
  std::vector<HttpClient> open;
  for (int i = 0; i < 2; ++i) {
    open.push_back(Client());
    auto response = open.back().Get("/echo", alice);
    ASSERT_TRUE(response.ok()) << i;
    EXPECT_EQ(response->status, 200) << i;
  }
  HttpClient extra = Client();
  auto refused = extra.Get("/echo", alice);
  ASSERT_TRUE(refused.ok()) << refused.status().ToString();
  EXPECT_EQ(refused->status, 429);
  EXPECT_EQ(refused->Header("Retry-After"), "1");
  EXPECT_NE(refused->body.find("at most 2 connections"), std::string::npos) << refused->body;
  EXPECT_TRUE(extra.WaitForClose(3));
  HttpClient bob = Client();
  auto other = bob.Get("/echo", {{"X-Key", "ok"}, {"X-Caller", "bob"}});
  ASSERT_TRUE(other.ok());
  EXPECT_EQ(other->status, 200);
  auto again = open[0].Get("/echo", alice);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->status, 200);
  EXPECT_EQ(open[0].connections_opened(), 1);
  open.pop_back();
  bool served = false;
  for (int attempt = 0; attempt < 50 && !served; ++attempt) {
    HttpClient next = Client();
    auto response = next.Get("/echo", alice);
    served = response.ok() && response->status == 200;
    if (!served) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(served);
}

// Framings that a proxy in front may read otherwise than furrowd: each gets 400 and the close,
// and the bytes after the header are never served as a request of their own.
TEST_F(HttpServerTest, TransferEncodingOtherThanChunkedGets400AndTheBodyIsNotServed) {
  StartServer();
  const std::string smuggled = "GET /peer HTTP/1.1\r\nHost: x\r\n\r\n";
  for (const std::string& framing :
       {std::string("Transfer-Encoding: xchunked\r\n"),
        std::string("Transfer-Encoding: chunked, identity\r\n"),
        std::string("Transfer-Encoding: gzip, chunked\r\n"),
        std::string("Transfer-Encoding: gzip\r\nTransfer-Encoding: chunked\r\n"),
        std::string("Transfer-Encoding: xchunked\r\nContent-Length: " +
                    std::to_string(smuggled.size()) + "\r\n")}) {
    HttpClient client = Client();
    auto response =
        RawExchange(client, "POST /echo HTTP/1.1\r\nHost: x\r\n" + framing + "\r\n" + smuggled);
    ASSERT_TRUE(response.ok()) << framing << response.status().ToString();
    EXPECT_EQ(response->status, 400) << framing;
    EXPECT_EQ(response->Header("Connection"), "close") << framing;
    const std::string rest = client.ReadUntilClose(3);
    EXPECT_EQ(rest.find("HTTP/1.1"), std::string::npos) << framing << rest;
  }
  HttpClient old = Client();
  auto http10 = RawExchange(old,
                            "POST /echo HTTP/1.0\r\nTransfer-Encoding: chunked\r\n\r\n"
                            "3\r\nabc\r\n0\r\n\r\n");
  ASSERT_TRUE(http10.ok());
  EXPECT_EQ(http10->status, 400);
  // Exactly "chunked" is served.
  HttpClient chunked = Client();
  auto served = RawExchange(chunked,
                            "POST /echo HTTP/1.1\r\nHost: x\r\n"
                            "Transfer-Encoding: Chunked\r\n\r\n3\r\nabc\r\n0\r\n\r\n");
  ASSERT_TRUE(served.ok());
  EXPECT_EQ(served->status, 200);
  EXPECT_EQ(served->body, "abc");
}

TEST_F(HttpServerTest, Http11RequestWithoutExactlyOneHostGets400) {
  StartServer();
  for (const std::string& request :
       {std::string("GET /echo HTTP/1.1\r\n\r\n"),
        std::string("GET /echo HTTP/1.1\r\nHost: a\r\nHost: b\r\n\r\n")}) {
    HttpClient client = Client();
    auto response = RawExchange(client, request);
    ASSERT_TRUE(response.ok()) << request << response.status().ToString();
    EXPECT_EQ(response->status, 400) << request;
    EXPECT_NE(response->body.find("Host"), std::string::npos) << response->body;
    EXPECT_TRUE(client.WaitForClose(3));
  }
  HttpClient old = Client();
  auto http10 = RawExchange(old, "GET /echo HTTP/1.0\r\n\r\n");  // Host is HTTP/1.1's
  ASSERT_TRUE(http10.ok());
  EXPECT_EQ(http10->status, 200);
}

TEST_F(HttpServerTest, EveryResponseSaysNoSniff) {
  StartServer();
  HttpClient client = Client();
  auto handled = client.Get("/echo");
  ASSERT_TRUE(handled.ok());
  EXPECT_EQ(handled->Header("X-Content-Type-Options"), "nosniff");
  auto refused = client.Get("/guarded");
  ASSERT_TRUE(refused.ok());
  EXPECT_EQ(refused->Header("X-Content-Type-Options"), "nosniff");
  auto too_large = client.Post("/echo", std::string(2000, 'x'));  // the transport's own 413
  ASSERT_TRUE(too_large.ok());
  EXPECT_EQ(too_large->status, 413);
  EXPECT_EQ(too_large->Header("X-Content-Type-Options"), "nosniff");
}

}  // namespace
}  // namespace furrow::server
