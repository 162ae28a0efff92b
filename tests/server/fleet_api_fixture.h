// The fixture of the fleet API tests: a real furrowd on this test process's own DDS domain with a
// short robot lease and re-send period (scripted robots come and go fast), a small field's
// missions, and readers of robots, missions and the event stream.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "api_fixture.h"
#include "fleet_support.h"

namespace furrow::testing {

class FleetApiFixture : public ApiTest {
 protected:
  FurrowdOptions Options() const override {
    FurrowdOptions options;
    options.args = {"--domain", std::to_string(TestDdsDomain()), "--robot-lease-s",
                    "1",        "--dispatch-resend-s",           "0.2"};
    for (const std::string& arg : ExtraArgs()) options.args.push_back(arg);
    return options;
  }
  // Further furrowd arguments of a test suite.
  virtual std::vector<std::string> ExtraArgs() const { return {}; }

  int64_t NewMission() {
    if (field_id_ == 0) {
      field_id_ = CreateField(R"({"name":"small","boundary":[[0,0],[12,0],[12,6],[0,6]]})");
    }
    return CreateMission(field_id_, {{"swath_width_m", 1.0}, {"measure_coverage", false}});
  }

  static std::string Base(int64_t mission) { return "/v1/missions/" + std::to_string(mission); }

  nlohmann::json Robot(const std::string& id) {
    return Json(Call("GET", "/v1/robots/" + id, viewer_));
  }

  bool WaitForRobotStatus(const std::string& id, const std::string& status) {
    return WaitUntil(
        [&] {
          ClientResponse response = Call("GET", "/v1/robots/" + id, viewer_);
          return response.status == 200 && Json(response).value("status", "") == status;
        },
        10);
  }

  std::string MissionStatus(int64_t id) {
    return Json(Call("GET", Base(id), viewer_)).value("status", "");
  }

  // Opens the event stream; the caller reads it with ReadUntilClose.
  HttpClient OpenEvents(int64_t mission_id, const std::string& query = "") {
    HttpClient client = daemon_->Client(10);
    EXPECT_TRUE(client.Connect().ok());
    EXPECT_TRUE(client
                    .SendRaw("GET " + Base(mission_id) + "/events" + query +
                             " HTTP/1.1\r\nHost: t\r\nAuthorization: Bearer " + viewer_ +
                             "\r\nAccept: text/event-stream\r\n\r\n")
                    .ok());
    return client;
  }

  int64_t field_id_ = 0;
};

}  // namespace furrow::testing
