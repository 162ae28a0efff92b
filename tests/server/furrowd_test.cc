// The real furrowd binary through FurrowdProcess: start, health, logs, signals, subcommands,
// configuration errors.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "support/furrowd_process.h"
#include "support/http_client.h"

namespace furrow::testing {
namespace {

std::unique_ptr<FurrowdProcess> StartOrDie(FurrowdOptions options = {}) {
  auto process = FurrowdProcess::Start(std::move(options));
  EXPECT_TRUE(process.ok()) << process.status().ToString();
  return process.ok() ? std::move(*process) : nullptr;
}

TEST(FurrowdTest, ServesHealthzAndStopsOnSigterm) {
  auto furrowd = StartOrDie();
  ASSERT_NE(furrowd, nullptr);
  HttpClient client = furrowd->Client();
  auto health = client.Get("/healthz");
  ASSERT_TRUE(health.ok()) << health.status().ToString();
  EXPECT_EQ(health->status, 200);
  EXPECT_EQ(health->body, R"({"status":"ok"})");
  ASSERT_TRUE(furrowd->WaitForLogEvent("request", 5));

  auto code = furrowd->Stop();
  ASSERT_TRUE(code.ok()) << code.status().ToString();
  EXPECT_EQ(*code, 0) << furrowd->StderrText();
  const auto requests = furrowd->LogEvents("request");
  ASSERT_EQ(requests.size(), 1u);
  EXPECT_EQ(requests[0]["method"], "GET");
  EXPECT_EQ(requests[0]["route"], "/healthz");
  EXPECT_EQ(requests[0]["status"], 200);
  EXPECT_TRUE(requests[0].contains("duration_ms"));
  EXPECT_TRUE(requests[0].contains("peer"));
  EXPECT_TRUE(requests[0].contains("ts"));
  EXPECT_EQ(furrowd->LogEvents("shutdown").size(), 1u);
  EXPECT_EQ(furrowd->LogEvents("stopped").size(), 1u);
}

TEST(FurrowdTest, SigintStopsGracefullyToo) {
  auto furrowd = StartOrDie();
  ASSERT_NE(furrowd, nullptr);
  auto code = furrowd->Stop(20, SIGINT);
  ASSERT_TRUE(code.ok());
  EXPECT_EQ(*code, 0);
  ASSERT_EQ(furrowd->LogEvents("shutdown").size(), 1u);
  EXPECT_EQ(furrowd->LogEvents("shutdown")[0]["signal"], "SIGINT");
}

TEST(FurrowdTest, FirstStartWritesTheAdminTokenPrivatelyAndLogsOnlyItsPath) {
  auto furrowd = StartOrDie();
  ASSERT_NE(furrowd, nullptr);
  const std::string token_path = furrowd->data_dir() + "/admin.token";
  EXPECT_EQ(furrowd->admin_token().rfind("fw_", 0), 0u) << furrowd->admin_token();
  struct stat info {};
  ASSERT_EQ(::stat(token_path.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0600u);
  ASSERT_EQ(::stat(furrowd->data_dir().c_str(), &info), 0);
  const auto created = furrowd->LogEvents("admin_token_created");
  ASSERT_EQ(created.size(), 1u);
  EXPECT_EQ(created[0]["path"], token_path);
  EXPECT_EQ(furrowd->StderrText().find(furrowd->admin_token()), std::string::npos);

  // A restart on the same data dir keeps the token and creates no other.
  const std::string token = furrowd->admin_token();
  ASSERT_TRUE(furrowd->Restart().ok());
  EXPECT_EQ(furrowd->admin_token(), token);
  EXPECT_EQ(furrowd->LogEvents("admin_token_created").size(), 1u);
  EXPECT_EQ(furrowd->LogEvents("listening").size(), 2u);
  HttpClient client = furrowd->Client();
  auto fields = client.Get("/v1/fields", {Bearer(token)});
  ASSERT_TRUE(fields.ok());
  EXPECT_EQ(fields->status, 200);
}

TEST(FurrowdTest, DataDirIsCreatedWithMode0700) {
  const std::string parent =
      (std::filesystem::temp_directory_path() / ("furrowd-mode-" + std::to_string(::getpid())))
          .string();
  FurrowdOptions options;
  options.data_dir = parent + "/nested/data";
  auto furrowd = StartOrDie(options);
  ASSERT_NE(furrowd, nullptr);
  struct stat info {};
  ASSERT_EQ(::stat(options.data_dir.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0700u);
  EXPECT_TRUE(std::filesystem::exists(options.data_dir + "/furrow.db"));
  furrowd.reset();
  std::filesystem::remove_all(parent);
}

// A data dir others may write to (here 0777) is set to 0700, and the log says so.
TEST(FurrowdTest, WorldWritableDataDirIsSetTo0700WithAWarning) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("furrowd-open-" + std::to_string(::getpid())))
          .string();
  std::filesystem::remove_all(dir);
  ASSERT_EQ(::mkdir(dir.c_str(), 0700), 0);
  ASSERT_EQ(::chmod(dir.c_str(), 0777), 0);  // past the umask
  FurrowdOptions options;
  options.data_dir = dir;
  auto furrowd = StartOrDie(options);
  ASSERT_NE(furrowd, nullptr);
  struct stat info {};
  ASSERT_EQ(::stat(dir.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 07777, 0700u);
  const auto fixed = furrowd->LogEvents("data_dir_mode_fixed");
  ASSERT_EQ(fixed.size(), 1u) << furrowd->StderrText();
  EXPECT_EQ(fixed[0]["level"], "warn");
  EXPECT_EQ(fixed[0]["data_dir"], dir);
  EXPECT_EQ(fixed[0]["old_mode"], "0777");
  EXPECT_EQ(fixed[0]["new_mode"], "0700");
  // Once private, a restart finds nothing to fix.
  ASSERT_TRUE(furrowd->Restart().ok());
  EXPECT_EQ(furrowd->LogEvents("data_dir_mode_fixed").size(), 1u);
  furrowd.reset();
  std::filesystem::remove_all(dir);
}

// A symbolic link planted at admin.token.tmp is not written through: the token goes to a fresh
// file, and the link's target is untouched.
TEST(FurrowdTest, AdminTokenIsNotWrittenThroughALinkAtItsTemporaryPath) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("furrowd-link-" + std::to_string(::getpid())))
          .string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir + "/data");
  ASSERT_EQ(::chmod((dir + "/data").c_str(), 0700), 0);
  const std::string victim = dir + "/victim";
  { std::ofstream(victim) << "keep me\n"; }
  std::filesystem::create_symlink(victim, dir + "/data/admin.token.tmp");
  FurrowdOptions options;
  options.data_dir = dir + "/data";
  auto furrowd = StartOrDie(options);
  ASSERT_NE(furrowd, nullptr);
  std::ifstream in(victim);
  std::string victim_text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(victim_text, "keep me\n");
  const std::string token_path = options.data_dir + "/admin.token";
  EXPECT_FALSE(std::filesystem::is_symlink(token_path));
  EXPECT_TRUE(std::filesystem::is_regular_file(token_path));
  EXPECT_EQ(furrowd->admin_token().rfind("fw_", 0), 0u) << furrowd->admin_token();
  EXPECT_FALSE(std::filesystem::exists(
      std::filesystem::symlink_status(options.data_dir + "/admin.token.tmp")));
  furrowd.reset();
  std::filesystem::remove_all(dir);
}

TEST(FurrowdTest, TokenCreatePrintsATokenThatAuthenticatesWithItsRole) {
  auto furrowd = StartOrDie();
  ASSERT_NE(furrowd, nullptr);
  const CommandResult created = RunFurrowd(
      {"token", "create", "--role", "viewer", "--name", "ci", "--data-dir", furrowd->data_dir()});
  ASSERT_EQ(created.exit_code, 0) << created.stderr_text;
  ASSERT_FALSE(created.stdout_text.empty());
  EXPECT_EQ(created.stdout_text.back(), '\n');
  const std::string token = created.stdout_text.substr(0, created.stdout_text.size() - 1);
  EXPECT_EQ(token.rfind("fw_", 0), 0u) << token;
  EXPECT_EQ(created.stderr_text.find(token), std::string::npos);

  HttpClient client = furrowd->Client();
  auto read = client.Get("/v1/fields", {Bearer(token)});
  ASSERT_TRUE(read.ok());
  EXPECT_EQ(read->status, 200);
  auto anonymous = client.Get("/v1/fields");
  ASSERT_TRUE(anonymous.ok());
  EXPECT_EQ(anonymous->status, 401);

  // --db names the database file directly.
  const CommandResult by_db =
      RunFurrowd({"token", "create", "--role", "admin", "--db", furrowd->database_path()});
  EXPECT_EQ(by_db.exit_code, 0) << by_db.stderr_text;
  EXPECT_NE(by_db.stdout_text, created.stdout_text);
}

TEST(FurrowdTest, TokenCreateRefusesAMissingDatabase) {
  const CommandResult result =
      RunFurrowd({"token", "create", "--role", "admin", "--db", "/nonexistent/furrow.db"});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_TRUE(result.stdout_text.empty());
  EXPECT_NE(result.stderr_text.find("/nonexistent/furrow.db"), std::string::npos);
}

TEST(FurrowdTest, BackupWritesACopyWhileRunning) {
  auto furrowd = StartOrDie();
  ASSERT_NE(furrowd, nullptr);
  const std::string copy = furrowd->data_dir() + "/copy.db";
  const CommandResult result =
      RunFurrowd({"backup", "--to", copy, "--data-dir", furrowd->data_dir()});
  EXPECT_EQ(result.exit_code, 0) << result.stderr_text;
  ASSERT_TRUE(std::filesystem::exists(copy));
  EXPECT_GT(std::filesystem::file_size(copy), 0u);
  // The copy is a database furrowd can serve, with the same admin token.
  FurrowdOptions options;
  options.data_dir = furrowd->data_dir() + "/restored";
  std::filesystem::create_directories(options.data_dir);
  std::filesystem::rename(copy, options.data_dir + "/furrow.db");
  auto restored = StartOrDie(options);
  ASSERT_NE(restored, nullptr);
  EXPECT_TRUE(restored->LogEvents("admin_token_created").empty());
  HttpClient client = restored->Client();
  auto fields = client.Get("/v1/fields", {Bearer(furrowd->admin_token())});
  ASSERT_TRUE(fields.ok());
  EXPECT_EQ(fields->status, 200);
}

TEST(FurrowdTest, BadConfigurationExitsWithCode2) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--threads", "0"},
                                               {"--listen", "nowhere"},
                                               {"--bogus"},
                                               {"--config", "/nonexistent.toml"}}) {
    const CommandResult result = RunFurrowd(args);
    EXPECT_EQ(result.exit_code, 2) << args[0];
    EXPECT_NE(result.stderr_text.find("furrowd:"), std::string::npos) << result.stderr_text;
  }
  const CommandResult from_env = RunFurrowd({}, {{"FURROW_SYNC", "sometimes"}});
  EXPECT_EQ(from_env.exit_code, 2);
  EXPECT_NE(from_env.stderr_text.find("FURROW_SYNC"), std::string::npos) << from_env.stderr_text;
}

TEST(FurrowdTest, HelpExitsZero) {
  const CommandResult result = RunFurrowd({"--help"});
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_NE(result.stdout_text.find("--listen"), std::string::npos);
}

TEST(FurrowdTest, PortInUseIsARuntimeFailure) {
  auto first = StartOrDie();
  ASSERT_NE(first, nullptr);
  const std::string dir = first->data_dir() + "/second";
  const CommandResult second = RunFurrowd(
      {"--listen", "127.0.0.1:" + std::to_string(first->port()), "--data-dir", dir}, {}, 20);
  EXPECT_EQ(second.exit_code, 1);
  EXPECT_NE(second.stderr_text.find("cannot bind"), std::string::npos) << second.stderr_text;
}

TEST(FurrowdTest, EnvironmentConfiguresTheDaemon) {
  FurrowdOptions options;
  options.env = {{"FURROW_LOG_LEVEL", "warn"}};
  auto furrowd = StartOrDie(options);
  ASSERT_NE(furrowd, nullptr);  // "listening" is written at every level
  HttpClient client = furrowd->Client();
  ASSERT_TRUE(client.Get("/healthz").ok());
  auto missing = client.Get("/no/such/route");
  ASSERT_TRUE(missing.ok());
  auto code = furrowd->Stop();
  ASSERT_TRUE(code.ok());
  EXPECT_EQ(*code, 0);
  EXPECT_TRUE(furrowd->LogEvents("request").empty());  // info lines are below warn
  EXPECT_EQ(furrowd->LogEvents("stopped").size(), 1u);
}

TEST(FurrowdTest, GarbageGets400AndTheDaemonKeepsServing) {
  auto furrowd = StartOrDie();
  ASSERT_NE(furrowd, nullptr);
  HttpClient raw = furrowd->Client();
  ASSERT_TRUE(raw.Connect().ok());
  ASSERT_TRUE(raw.SendRaw("\x01\x02 garbage\r\n\r\n").ok());
  auto response = raw.ReadResponse();
  ASSERT_TRUE(response.ok()) << response.status().ToString();
  EXPECT_EQ(response->status, 400);
  EXPECT_EQ(response->Header("Content-Type"), "application/problem+json");
  EXPECT_TRUE(raw.WaitForClose(5));
  HttpClient client = furrowd->Client();
  auto health = client.Get("/healthz");
  ASSERT_TRUE(health.ok());
  EXPECT_EQ(health->status, 200);
}

}  // namespace
}  // namespace furrow::testing
