// Streamed responses (HttpResponse::start_stream) through the real transport on a loopback
// port: header framing, ordered bytes, the end by the producer, by the client and by Stop(),
// heartbeats, and the release of held resources.
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "server/http_server.h"
#include "support/dds_domain.h"
#include "support/http_client.h"

namespace furrow::server {
namespace {

using furrow::testing::HttpClient;
using furrow::testing::WaitUntil;

// /events?n=N writes N events and closes; /open keeps the stream open and hands it to the test.
class StreamHandler : public api::HttpHandler {
 public:
  api::HttpResponse Handle(const api::HttpRequest& request) override {
    api::HttpResponse response;
    response.SetHeader("Content-Type", "text/event-stream");
    response.SetHeader("Content-Length", "999");  // must not reach the wire
    if (request.target.rfind("/events", 0) == 0) {
      response.start_stream = [](std::shared_ptr<api::ResponseStream> stream) {
        for (int i = 0; i < 3; ++i) {
          EXPECT_TRUE(stream->Write("data: " + std::to_string(i) + "\n\n"));
        }
        stream->Close();
        EXPECT_FALSE(stream->Write("data: after close\n\n"));
      };
    } else {
      response.start_stream = [this](std::shared_ptr<api::ResponseStream> stream) {
        auto resource = std::make_shared<int>(7);
        held = resource;
        stream->Hold(resource);
        std::lock_guard<std::mutex> lock(mu);
        open = stream;
      };
    }
    return response;
  }

  std::shared_ptr<api::ResponseStream> Open() {
    std::lock_guard<std::mutex> lock(mu);
    return open;
  }

  std::mutex mu;
  std::shared_ptr<api::ResponseStream> open;
  std::weak_ptr<int> held;
};

class HttpStreamTest : public ::testing::Test {
 protected:
  void Start(double heartbeat_s = 15) {
    HttpServerOptions options;
    options.threads = 2;
    options.stream_heartbeat_s = heartbeat_s;
    options.drain_timeout_s = 2;
    auto server = HttpServer::Start(options, &handler_);
    ASSERT_TRUE(server.ok()) << server.status().ToString();
    server_ = std::move(server).value();
  }

  HttpClient Request(const std::string& target) {
    HttpClient client(server_->port(), 5);
    EXPECT_TRUE(client.Connect().ok());
    EXPECT_TRUE(client.SendRaw("GET " + target + " HTTP/1.1\r\nHost: t\r\n\r\n").ok());
    return client;
  }

  StreamHandler handler_;
  std::unique_ptr<HttpServer> server_;
};

TEST_F(HttpStreamTest, BodyIsFramedByTheCloseAndArrivesInOrder) {
  Start();
  HttpClient client = Request("/events");
  const std::string bytes = client.ReadUntilClose(5);
  const std::size_t body = bytes.find("\r\n\r\n");
  ASSERT_NE(body, std::string::npos) << bytes;
  const std::string head = bytes.substr(0, body);
  EXPECT_EQ(head.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << head;
  EXPECT_NE(head.find("Connection: close"), std::string::npos) << head;
  EXPECT_NE(head.find("text/event-stream"), std::string::npos) << head;
  EXPECT_EQ(head.find("Content-Length"), std::string::npos) << head;
  EXPECT_EQ(bytes.substr(body + 4), "data: 0\n\ndata: 1\n\ndata: 2\n\n");
}

TEST_F(HttpStreamTest, ClientGoneEndsTheStreamAndReleasesHeldResources) {
  Start();
  {
    HttpClient client = Request("/open");
    ASSERT_TRUE(WaitUntil([&] { return handler_.Open() != nullptr; }, 5));
    EXPECT_TRUE(handler_.Open()->Write("data: hello\n\n"));
    EXPECT_FALSE(handler_.held.expired());
  }  // the client closes its socket
  EXPECT_TRUE(WaitUntil([&] { return handler_.held.expired(); }, 5));
  EXPECT_TRUE(WaitUntil([&] { return !handler_.Open()->Write("data: anyone?\n\n"); }, 5));
}

TEST_F(HttpStreamTest, HeartbeatsKeepAnIdleStreamAlive) {
  Start(0.05);
  HttpClient client = Request("/open");
  ASSERT_TRUE(WaitUntil([&] { return handler_.Open() != nullptr; }, 5));
  std::thread closer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    handler_.Open()->Close();
  });
  const std::string bytes = client.ReadUntilClose(5);
  closer.join();
  const std::string body = bytes.substr(bytes.find("\r\n\r\n") + 4);
  EXPECT_GE(body.size(), 3 * 3u) << body;  // several ":\n\n" in 400 ms at 50 ms
  EXPECT_EQ(body.find_first_not_of(":\n"), std::string::npos) << body;
}

TEST_F(HttpStreamTest, StopEndsOpenStreamsAfterTheirQueuedBytes) {
  Start();
  HttpClient client = Request("/open");
  ASSERT_TRUE(WaitUntil([&] { return handler_.Open() != nullptr; }, 5));
  EXPECT_TRUE(handler_.Open()->Write("data: last words\n\n"));
  const auto start = std::chrono::steady_clock::now();
  server_->Stop();
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
  const std::string bytes = client.ReadUntilClose(5);
  EXPECT_NE(bytes.find("data: last words\n\n"), std::string::npos) << bytes;
  EXPECT_TRUE(handler_.held.expired());
  EXPECT_FALSE(handler_.Open()->Write("data: too late\n\n"));
}

TEST_F(HttpStreamTest, AClientThatDoesNotReadIsCutOff) {
  HttpServerOptions options;
  options.max_stream_queue_bytes = 64 * 1024;
  auto server = HttpServer::Start(options, &handler_);
  ASSERT_TRUE(server.ok());
  server_ = std::move(server).value();
  HttpClient client = Request("/open");
  ASSERT_TRUE(WaitUntil([&] { return handler_.Open() != nullptr; }, 5));
  // The client never reads: socket buffers fill, then the queue passes its bound.
  const std::string chunk(16 * 1024, 'x');
  bool refused = false;
  for (int i = 0; i < 100000 && !refused; ++i) refused = !handler_.Open()->Write(chunk);
  EXPECT_TRUE(refused);
  EXPECT_TRUE(WaitUntil([&] { return handler_.held.expired(); }, 5));
}

}  // namespace
}  // namespace furrow::server
