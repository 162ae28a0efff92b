// server::ParseHttpRequest (server/http_request_parse.h): furrowd's request parsing on bytes in
// memory, as the HTTP fuzz target drives it.
#include "server/http_request_parse.h"

#include <gtest/gtest.h>

#include <string>

namespace furrow::server {
namespace {

TEST(HttpRequestParse, TranslatesLikeTheServer) {
  StatusOr<ParsedHttpRequest> parsed = ParseHttpRequest(
      "POST /v1/fields?x=1 HTTP/1.1\r\nHost: a\r\nX-Tag: one\r\nx-tag: two\r\n"
      "Content-Length: 2\r\n\r\n{}");
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  EXPECT_EQ(parsed->request.method, "POST");
  EXPECT_EQ(parsed->request.target, "/v1/fields?x=1");
  EXPECT_EQ(parsed->request.Header("x-tag"), "one, two");
  EXPECT_EQ(parsed->request.body, "{}");
  EXPECT_TRUE(parsed->keep_alive);
  EXPECT_EQ(parsed->version, 11u);
}

TEST(HttpRequestParse, DecodesAChunkedBodyAndHttp10) {
  StatusOr<ParsedHttpRequest> chunked = ParseHttpRequest(
      "POST / HTTP/1.1\r\nHost: a\r\nTransfer-Encoding: chunked\r\n\r\n"
      "2\r\n{}\r\n0\r\n\r\n");
  ASSERT_TRUE(chunked.ok()) << chunked.status().ToString();
  EXPECT_EQ(chunked->request.body, "{}");
  StatusOr<ParsedHttpRequest> old = ParseHttpRequest("GET / HTTP/1.0\r\n\r\n");
  ASSERT_TRUE(old.ok());
  EXPECT_FALSE(old->keep_alive);
}

// Found by fuzz_http_handler: a body shorter than its Content-Length made the parse loop spin
// forever (the parser consumed nothing more and reported no error).
TEST(HttpRequestParse, BodyShorterThanContentLengthIsIncompleteNotAHang) {
  StatusOr<ParsedHttpRequest> parsed =
      ParseHttpRequest("POST /v1/fields HTTP/1.1\r\nContent-Length: 227\r\n\r\n{\"boundary\"");
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.status().code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(ParseHttpRequest("GET / HTTP/1.1\r\nHost: a\r\n").ok());  // header cut short
  EXPECT_FALSE(ParseHttpRequest("").ok());
}

TEST(HttpRequestParse, LimitsAreTheServers) {
  HttpServerOptions options;
  options.max_header_bytes = 64;
  options.max_body_bytes = 4;
  const std::string long_header = "GET / HTTP/1.1\r\nX: " + std::string(100, 'a') + "\r\n\r\n";
  EXPECT_EQ(ParseHttpRequest(long_header, options).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(ParseHttpRequest("POST / HTTP/1.1\r\nContent-Length: 5\r\n\r\nhello", options)
                .status()
                .code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(ParseHttpRequest("BAD\r\n\r\n").status().code(), StatusCode::kInvalidArgument);
}

// The header checks are the server's: a framing a proxy may read otherwise is not a request.
TEST(HttpRequestParse, RefusesWhatTheServerAnswers400) {
  for (const char* bytes : {"GET / HTTP/1.1\r\n\r\n",
                            "POST / HTTP/1.1\r\nHost: a\r\nTransfer-Encoding: xchunked\r\n\r\n",
                            "POST / HTTP/1.1\r\nHost: a\r\nTransfer-Encoding: xchunked\r\n"
                            "Content-Length: 2\r\n\r\n{}"}) {
    StatusOr<ParsedHttpRequest> parsed = ParseHttpRequest(bytes);
    EXPECT_EQ(parsed.status().code(), StatusCode::kInvalidArgument) << bytes;
  }
}

}  // namespace
}  // namespace furrow::server
