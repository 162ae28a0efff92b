// Big missions against a real furrowd: the stored document keeps the segments without the path
// samples, a read rebuilds them byte for byte, ?path=none leaves them out, documents stored with
// their samples are still served, and the CSV and GeoJSON renders (and the telemetry CSV) are
// written chunked as they are produced, equal to the whole render, and bounded by the write
// deadline for a client that stops reading.
#include <chrono>
#include <fstream>
#include <string>
#include <thread>

#include "api/codec.h"
#include "api/geojson.h"
#include "api/plan_params.h"
#include "engine/path.h"
#include "engine/planner.h"
#include "server/api_fixture.h"
#include "server/run_support.h"
#include "storage/store.h"
#include "support/dds_domain.h"
#include "support/timeout_scale.h"

namespace furrow::testing {
namespace {

using nlohmann::json;

class MissionStreamingApiTest : public ApiTest {
 protected:
  storage::MissionRecord StoredMission(int64_t id) {
    StatusOr<storage::MissionRecord> record = OpenStore()->GetMission(id);
    EXPECT_TRUE(record.ok()) << record.status().ToString();
    return record.ok() ? std::move(record).value() : storage::MissionRecord{};
  }

  std::string StoredProjection(int64_t field_id) {
    StatusOr<storage::FieldRecord> field = OpenStore()->GetField(field_id);
    EXPECT_TRUE(field.ok());
    return field.ok() ? field->projection : "";
  }

  static std::string Target(int64_t mission) { return "/v1/missions/" + std::to_string(mission); }

  // The body MissionBody() made before paths were stored as segments: the envelope's members
  // then those of `document`.
  static std::string EnvelopeThen(const json& read, const json& document) {
    json envelope = json::object();
    for (const char* key : {"id", "name", "field_id", "status", "robot_id", "current_run_id",
                            "created_at", "updated_at"}) {
      envelope[key] = read[key];
    }
    std::string body = envelope.dump();
    body.pop_back();
    return body + "," + document.dump().substr(1);
  }
};

TEST_F(MissionStreamingApiTest, StoredDocumentHasNoSamplesAndTheReadRebuildsThePlannedOnes) {
  const int64_t field_id = CreateField(PaperFieldJson());
  const json request = {{"field_id", field_id}, {"order", "paper"}};
  ClientResponse created = Call("POST", "/v1/missions", operator_, request.dump());
  ASSERT_EQ(created.status, 201) << created.body;
  const int64_t mission = Json(created)["id"].get<int64_t>();

  const storage::MissionRecord record = StoredMission(mission);
  const json stored = json::parse(record.document);
  EXPECT_FALSE(stored.contains("path"));
  EXPECT_FALSE(stored.contains("speeds_mps"));
  EXPECT_FALSE(stored["segments"].empty());

  // The same plan made here: its samples are the ones the read rebuilt from the segments.
  api::ApiResult<Field> field = api::FieldFromJson(json::parse(PaperFieldJson()));
  ASSERT_TRUE(field.ok());
  json params_json = request;
  params_json.erase("field_id");
  api::ApiResult<PlanParams> params = api::PlanParamsFromJson(params_json);
  ASSERT_TRUE(params.ok());
  StatusOr<Mission> planned = Plan(*field, *params);
  ASSERT_TRUE(planned.ok()) << planned.status().ToString();
  const json planned_json = api::MissionToJson(*planned);

  ClientResponse read = Call("GET", Target(mission), viewer_);
  ASSERT_EQ(read.status, 200);
  EXPECT_EQ(read.Header("Transfer-Encoding"), "chunked");
  const json body = Json(read);
  EXPECT_EQ(body["path"], planned_json["path"]);
  EXPECT_EQ(body["speeds_mps"], planned_json["speeds_mps"]);
  // Byte for byte what furrowd answered when the document held the samples.
  json with_samples = stored;
  with_samples["path"] = planned_json["path"];
  with_samples["speeds_mps"] = planned_json["speeds_mps"];
  EXPECT_EQ(read.body, EnvelopeThen(body, with_samples));
  // The POST's answer is the same document.
  EXPECT_EQ(created.body, read.body);
  EXPECT_EQ(created.Header("ETag"), read.Header("ETag"));
}

TEST_F(MissionStreamingApiTest, PathNoneIsTheStoredDocumentWithItsOwnETag) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  ClientResponse full = Call("GET", Target(mission), viewer_);
  ClientResponse none = Call("GET", Target(mission) + "?path=none", viewer_);
  ASSERT_EQ(none.status, 200) << none.body;
  EXPECT_EQ(none.Header("Transfer-Encoding"), "");  // the stored text as it is, with a length
  const json without = Json(none);
  EXPECT_FALSE(without.contains("path"));
  EXPECT_FALSE(without.contains("speeds_mps"));
  json expected = Json(full);
  expected.erase("path");
  expected.erase("speeds_mps");
  EXPECT_EQ(without, expected);
  EXPECT_NE(none.Header("ETag"), full.Header("ETag"));
  EXPECT_EQ(Call("GET", Target(mission) + "?path=none", viewer_, "",
                 {{"If-None-Match", none.Header("ETag")}})
                .status,
            304);
  EXPECT_EQ(Call("GET", Target(mission) + "?path=full", viewer_).body, full.body);
  ExpectProblem(Call("GET", Target(mission) + "?path=some", viewer_), 400);
}

TEST_F(MissionStreamingApiTest, DocumentStoredWithItsSamplesIsStillServed) {
  const int64_t field_id = CreateField(PaperFieldJson());
  const int64_t planned = CreateMission(field_id);
  const json compact = Json(Call("GET", Target(planned) + "?path=none", viewer_));
  // A document as furrowd stored it before: every sample in `path` and `speeds_mps`.
  api::ApiResult<Mission> mission = api::MissionFromJson(compact);
  ASSERT_TRUE(mission.ok());
  api::ApiResult<Field> field = api::FieldFromJson(json::parse(PaperFieldJson()));
  api::MissionJsonOptions options;
  options.field = &*field;
  storage::MissionRecord old;
  old.field_id = field_id;
  old.request_json = R"({"field_id":1})";
  old.document = api::MissionToJson(*mission, options).dump();
  StatusOr<storage::InsertOutcome> inserted = OpenStore()->InsertMission(old, nullptr);
  ASSERT_TRUE(inserted.ok()) << inserted.status().ToString();
  const int64_t id = inserted->id;

  ClientResponse full = Call("GET", Target(id), viewer_);
  ASSERT_EQ(full.status, 200);
  EXPECT_EQ(full.body, EnvelopeThen(Json(full), json::parse(old.document)));
  ClientResponse none = Call("GET", Target(id) + "?path=none", viewer_);
  ASSERT_EQ(none.status, 200);
  EXPECT_FALSE(Json(none).contains("path"));
  EXPECT_EQ(Json(none)["segments"], compact["segments"]);
  ClientResponse csv = Call("GET", Target(id), viewer_, "", {{"Accept", "text/csv"}});
  ASSERT_EQ(csv.status, 200);
  EXPECT_EQ(csv.body, api::MissionPathCsv(compact, ""));
}

TEST_F(MissionStreamingApiTest, CsvAndGeoJsonArriveChunkedAndEqualTheWholeRender) {
  ClientResponse field = Call("POST", "/v1/fields", operator_, GeoFieldFeature().dump());
  ASSERT_EQ(field.status, 201) << field.body;
  const int64_t field_id = Json(field)["id"].get<int64_t>();
  const int64_t mission = CreateMission(field_id);
  const json document = json::parse(StoredMission(mission).document);
  const std::string projection = StoredProjection(field_id);
  ASSERT_FALSE(projection.empty());

  ClientResponse csv = Call("GET", Target(mission), viewer_, "", {{"Accept", "text/csv"}});
  ASSERT_EQ(csv.status, 200);
  EXPECT_EQ(csv.Header("Transfer-Encoding"), "chunked");
  EXPECT_EQ(csv.Header("Content-Length"), "");
  const std::string whole_csv = api::MissionPathCsv(document, projection);
  ASSERT_FALSE(whole_csv.empty());
  EXPECT_EQ(csv.body, whole_csv);

  ClientResponse geo =
      Call("GET", Target(mission), viewer_, "", {{"Accept", "application/geo+json"}});
  ASSERT_EQ(geo.status, 200);
  EXPECT_EQ(geo.Header("Transfer-Encoding"), "chunked");
  api::ApiResult<json> whole_geo = api::MissionToGeoJson(document, projection);
  ASSERT_TRUE(whole_geo.ok());
  EXPECT_EQ(geo.body, whole_geo->dump());
  // The ETag still answers 304, before any rendering.
  EXPECT_EQ(Call("GET", Target(mission), viewer_, "",
                 {{"Accept", "text/csv"}, {"If-None-Match", csv.Header("ETag")}})
                .status,
            304);
  // Kept alive after a chunked body: the next request on the same connection is answered.
  HttpClient client = daemon_->Client(30);
  const HeaderList viewer = {{"Authorization", "Bearer " + viewer_}, {"Accept", "text/csv"}};
  ASSERT_TRUE(client.Get(Target(mission), viewer).ok());
  StatusOr<ClientResponse> again = client.Get(Target(mission), viewer);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(again->body, whole_csv);
  EXPECT_EQ(client.connections_opened(), 1);
}

TEST_F(MissionStreamingApiTest, HttpTenGetsTheProducedBodyUntilTheClose) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  const std::string whole_csv =
      api::MissionPathCsv(json::parse(StoredMission(mission).document), "");
  HttpClient client = daemon_->Client(30);
  ASSERT_TRUE(client.Connect().ok());
  ASSERT_TRUE(client
                  .SendRaw("GET " + Target(mission) +
                           " HTTP/1.0\r\nAccept: text/csv\r\nAuthorization: Bearer " + viewer_ +
                           "\r\n\r\n")
                  .ok());
  const std::string received = client.ReadUntilClose(30);
  const std::size_t body = received.find("\r\n\r\n");
  ASSERT_NE(body, std::string::npos);
  EXPECT_EQ(received.substr(0, body).find("Transfer-Encoding"), std::string::npos);
  EXPECT_EQ(received.substr(body + 4), whole_csv);
}

TEST_F(MissionStreamingApiTest, TelemetryCsvIsChunked) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  std::vector<storage::TelemetryRow> rows;
  for (int64_t seq = 0; seq < 5000; ++seq) {
    rows.push_back({mission, seq, 0.1 * seq, 0.01 * seq, 1, 0, 0.5, 0.001, 0, 0, 0.05 * seq});
  }
  std::unique_ptr<storage::Store> store = OpenStore();
  testing::StoreEndedRun(*store, mission, rows);
  ClientResponse csv =
      Call("GET", Target(mission) + "/telemetry?limit=5000", viewer_, "", {{"Accept", "text/csv"}});
  ASSERT_EQ(csv.status, 200);
  EXPECT_EQ(csv.Header("Transfer-Encoding"), "chunked");
  EXPECT_EQ(std::count(csv.body.begin(), csv.body.end(), '\n'), 5001);
  EXPECT_EQ(csv.body.substr(csv.body.rfind('\n', csv.body.size() - 2) + 1),
            "4999,499.9,49.99,1,0,0.5,0.001,0,0,249.95\n");
}

// furrowd's peak resident memory (VmHWM) over a read from a freshly reset peak: writing 5 to
// /proc/PID/clear_refs sets the peak to the current RSS.
class ReadPeakKiB {
 public:
  explicit ReadPeakKiB(pid_t pid) : pid_(pid) {
    std::ofstream(Proc("clear_refs")) << "5";
    before_kib_ = Field("VmRSS:");
  }
  // How far the peak rose above the RSS at construction.
  long RiseKiB() const { return Field("VmHWM:") - before_kib_; }
  long before_kib() const { return before_kib_; }

 private:
  std::string Proc(const char* name) const { return "/proc/" + std::to_string(pid_) + "/" + name; }
  long Field(const std::string& name) const {
    std::ifstream status(Proc("status"));
    std::string line;
    while (std::getline(status, line)) {
      if (line.rfind(name, 0) == 0) return std::stol(line.substr(name.size()));
    }
    ADD_FAILURE() << name << " not in " << Proc("status");
    return 0;
  }

  const pid_t pid_;
  long before_kib_ = 0;
};

// Over a million path samples are more than 56 MB in memory: furrowd serves them a window at a
// time, so its peak while serving the JSON with samples or the CSV rises by a few megabytes (a
// quarter of the path at most here).
TEST_F(MissionStreamingApiTest, ServingAMillionSamplesKeepsFurrowdsPeakFarBelowThePath) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()), {{"sample_step_m", 0.001}});
  const json document = json::parse(StoredMission(mission).document);
  api::MissionDecodeOptions segments_only;
  segments_only.sample_path = false;
  const api::ApiResult<Mission> decoded = api::MissionFromJson(document, segments_only);
  ASSERT_TRUE(decoded.ok());
  const double samples = PathSampleCount(decoded->segments, decoded->params.sample_step_m);
  ASSERT_GT(samples, 1e6);
  const long path_kib = static_cast<long>(samples * sizeof(PathSample) / 1024);
  for (const char* accept : {"application/json", "text/csv"}) {
    SCOPED_TRACE(accept);
    const ReadPeakKiB peak(daemon_->pid());
    ASSERT_GT(peak.before_kib(), 0);
    ClientResponse read = Call("GET", Target(mission), viewer_, "", {{"Accept", accept}});
    ASSERT_EQ(read.status, 200);
    EXPECT_GT(read.body.size(), 20u * 1000 * 1000);
    EXPECT_LT(peak.RiseKiB(), path_kib / 4) << "the path is " << path_kib << " KiB";
  }
}

// furrowd with a short write deadline and one worker: a client that asks for a render larger
// than the socket buffers and never reads is closed at the deadline; meanwhile and after, the
// worker serves others.
class StalledReaderTest : public MissionStreamingApiTest {
 protected:
  static constexpr double kWriteTimeout_s = 2;
  FurrowdOptions Options() const override {
    FurrowdOptions options;
    options.args = {"--body-timeout-s", std::to_string(ScaledTimeout(kWriteTimeout_s)),
                    "--worker-threads", "1",
                    "--domain",         std::to_string(TestDdsDomain())};
    return options;
  }
};

TEST_F(StalledReaderTest, ClientThatStopsReadingIsClosedAtTheWriteDeadline) {
  // A 1 mm sample step: a million samples, a CSV of tens of megabytes.
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()), {{"sample_step_m", 0.001}});
  HttpClient stalled = daemon_->Client(30);
  ASSERT_TRUE(stalled.Connect().ok());
  ASSERT_TRUE(stalled
                  .SendRaw("GET " + Target(mission) +
                           " HTTP/1.1\r\nHost: 127.0.0.1\r\nAccept: text/csv\r\n"
                           "Authorization: Bearer " +
                           viewer_ + "\r\n\r\n")
                  .ok());
  // While it stalls, heavy work (a render on the one worker) and light requests are served.
  const int64_t small = CreateMission(CreateField(PaperFieldJson()));
  EXPECT_EQ(Call("GET", Target(small), viewer_, "", {{"Accept", "application/geo+json"}}).status,
            200);
  EXPECT_EQ(Call("GET", "/healthz", "").status, 200);
  std::this_thread::sleep_for(
      std::chrono::duration<double>(ScaledTimeout(kWriteTimeout_s) * 2 + 1));
  const std::string received = stalled.ReadUntilClose(20);
  EXPECT_EQ(received.rfind("HTTP/1.1 200 OK\r\n", 0), 0u);
  EXPECT_NE(received.find("Transfer-Encoding: chunked"), std::string::npos);
  // Cut: the last chunk never came, and far fewer bytes than the whole.
  EXPECT_NE(received.substr(received.size() - 5), "0\r\n\r\n");
  EXPECT_LT(received.size(), 20u * 1000 * 1000);
  EXPECT_EQ(Call("GET", Target(small), viewer_, "", {{"Accept", "text/csv"}}).status, 200);
}

}  // namespace
}  // namespace furrow::testing
