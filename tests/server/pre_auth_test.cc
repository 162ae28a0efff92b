// What a client without a valid token may make a real furrowd hold, and how furrowd reads a
// request line: bodies refused at the header, event streams limited per token and per address
// and ended when their token is revoked, encoded slashes, and nosniff on the API's responses.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "server/api_fixture.h"
#include "support/dds_domain.h"
#include "support/timeout_scale.h"

namespace furrow::testing {
namespace {

constexpr int kStreamsPerToken = 2;
constexpr int kStreamsPerAddress = 3;

class PreAuthTest : public ApiTest {
 protected:
  FurrowdOptions Options() const override {
    FurrowdOptions options;
    options.args = {"--max-streams-per-token",
                    std::to_string(kStreamsPerToken),
                    "--max-streams-per-address",
                    std::to_string(kStreamsPerAddress),
                    "--domain",
                    std::to_string(TestDdsDomain())};
    return options;
  }

  // Sends a request header (and no body) on a new connection.
  HttpClient SendHeader(const std::string& header) {
    HttpClient client = daemon_->Client(5);
    EXPECT_TRUE(client.Connect().ok());
    EXPECT_TRUE(client.SendRaw(header).ok());
    return client;
  }

  // Opens a mission's event stream with `token`; returns the connection and, in *head, the
  // first bytes of the answer.
  HttpClient OpenEvents(int64_t mission_id, const std::string& token, std::string* head) {
    HttpClient client = SendHeader("GET /v1/missions/" + std::to_string(mission_id) +
                                   "/events HTTP/1.1\r\nHost: t\r\nAuthorization: Bearer " + token +
                                   "\r\nAccept: text/event-stream\r\n\r\n");
    *head = client.ReadUntilClose(1);
    return client;
  }

  static bool IsStream(const std::string& head) {
    return head.rfind("HTTP/1.1 200 OK\r\n", 0) == 0 &&
           head.find("text/event-stream") != std::string::npos;
  }

  int64_t PlannedMission() {
    return CreateMission(CreateField(R"({"name":"small","boundary":[[0,0],[12,0],[12,6],[0,6]]})"),
                         {{"swath_width_m", 1.0}, {"measure_coverage", false}});
  }
};

TEST_F(PreAuthTest, BodyForARouteThatNeedsATokenIsRefusedBeforeItIsRead) {
  // 4 MB announced, none sent: only an answer at the header can come back.
  const std::string post =
      "POST /v1/fields HTTP/1.1\r\nHost: t\r\nContent-Type: application/json"
      "\r\nContent-Length: 4000000\r\n";
  for (const auto& [credential, status] : std::vector<std::pair<std::string, int>>{
           {"", 401},
           {"Authorization: Bearer fw_wrong\r\n", 401},
           {"Authorization: Bearer " + viewer_ + "\r\n", 403}}) {
    HttpClient client = SendHeader(post + credential + "\r\n");
    StatusOr<ClientResponse> response = client.ReadResponse();
    ASSERT_TRUE(response.ok()) << credential << response.status().ToString();
    EXPECT_EQ(response->status, status) << response->body;
    EXPECT_EQ(response->Header("Content-Type"), "application/problem+json");
    EXPECT_EQ(response->Header("Connection"), "close");
    EXPECT_TRUE(client.WaitForClose(5));
  }
  // A route that does not exist is answered at the header too.
  HttpClient nowhere = SendHeader("POST /v1/nowhere HTTP/1.1\r\nHost: t\r\nAuthorization: Bearer " +
                                  operator_ + "\r\nContent-Length: 4000000\r\n\r\n");
  StatusOr<ClientResponse> missing = nowhere.ReadResponse();
  ASSERT_TRUE(missing.ok()) << missing.status().ToString();
  EXPECT_EQ(missing->status, 404);
  // The open login form takes no large body from a client without a token.
  HttpClient login = SendHeader(
      "POST /login HTTP/1.1\r\nHost: t\r\nContent-Type: application/x-www-form-urlencoded\r\n"
      "Content-Length: 4000000\r\n\r\n");
  StatusOr<ClientResponse> too_large = login.ReadResponse();
  ASSERT_TRUE(too_large.ok()) << too_large.status().ToString();
  EXPECT_EQ(too_large->status, 413);
  // With a token of the right role the body is read and handled.
  EXPECT_EQ(Call("POST", "/v1/fields", operator_, PaperFieldJson()).status, 201);
  ExpectStillServing();
}

TEST_F(PreAuthTest, EncodedSlashInThePathIsRefusedNotRoutedAsASeparator) {
  for (const char* target : {"/v1%2Ftokens", "/v1%2ftokens", "/v1/fields%2F1"}) {
    ExpectProblem(Call("GET", target, admin_), 400, "", "%2F");
  }
  EXPECT_EQ(Call("GET", "/v1/tokens", admin_).status, 200);
  // Other encoded characters still decode.
  EXPECT_EQ(Call("GET", "/v1/%74okens", admin_).status, 200);
}

TEST_F(PreAuthTest, ApiResponsesSayNoSniff) {
  const ClientResponse listed = Call("GET", "/v1/fields", viewer_);
  EXPECT_EQ(listed.status, 200);
  EXPECT_EQ(listed.Header("X-Content-Type-Options"), "nosniff");
  const ClientResponse problem = Call("GET", "/v1/fields/999", viewer_);
  EXPECT_EQ(problem.status, 404);
  EXPECT_EQ(problem.Header("X-Content-Type-Options"), "nosniff");
  EXPECT_EQ(Call("GET", "/healthz", "").Header("X-Content-Type-Options"), "nosniff");
}

TEST_F(PreAuthTest, EventStreamsBeyondTheTokenAndAddressLimitsGet429) {
  const int64_t mission = PlannedMission();
  std::vector<HttpClient> streams;
  std::string head;
  for (int i = 0; i < kStreamsPerToken; ++i) {
    streams.push_back(OpenEvents(mission, viewer_, &head));
    ASSERT_TRUE(IsStream(head)) << i << ": " << head;
  }
  HttpClient refused = OpenEvents(mission, viewer_, &head);
  EXPECT_EQ(head.rfind("HTTP/1.1 429 ", 0), 0u) << head;
  EXPECT_NE(head.find("Retry-After: 10\r\n"), std::string::npos) << head;
  EXPECT_NE(head.find("open event streams, the most one token may hold"), std::string::npos);

  // Another token from the same address: up to the address's limit.
  const std::string other = NewToken("viewer");
  streams.push_back(OpenEvents(mission, other, &head));
  ASSERT_TRUE(IsStream(head)) << head;
  HttpClient over_address = OpenEvents(mission, other, &head);
  EXPECT_EQ(head.rfind("HTTP/1.1 429 ", 0), 0u) << head;
  EXPECT_NE(head.find("the most one address may hold"), std::string::npos) << head;

  // A stream that ends frees its slot.
  streams.front().Close();
  EXPECT_TRUE(WaitUntil(
      [&] {
        HttpClient again = OpenEvents(mission, viewer_, &head);
        if (!IsStream(head)) return false;
        streams.push_back(std::move(again));
        return true;
      },
      ScaledTimeout(5), 0.1));
}

TEST_F(PreAuthTest, RevokingATokenEndsItsOpenStreams) {
  const int64_t mission = PlannedMission();
  ClientResponse created = Call("POST", "/v1/tokens", admin_, R"({"role":"viewer"})");
  ASSERT_EQ(created.status, 201) << created.body;
  const std::string doomed = Json(created).value("token", "");
  const int64_t doomed_id = Json(created).value("id", int64_t{0});
  std::string head;
  HttpClient revoked = OpenEvents(mission, doomed, &head);
  ASSERT_TRUE(IsStream(head)) << head;
  HttpClient kept = OpenEvents(mission, viewer_, &head);
  ASSERT_TRUE(IsStream(head)) << head;

  EXPECT_EQ(Call("DELETE", "/v1/tokens/" + std::to_string(doomed_id), admin_).status, 204);
  EXPECT_TRUE(revoked.WaitForClose(ScaledTimeout(5)));
  EXPECT_FALSE(kept.WaitForClose(1));  // another token's stream goes on
}

}  // namespace
}  // namespace furrow::testing
