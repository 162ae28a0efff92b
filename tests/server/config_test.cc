// furrowd's configuration (server/config.h): flags, environment, config file, defaults, and
// the errors for bad values.
#include "server/config.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace furrow::server {
namespace {

class ConfigTest : public ::testing::Test {
 protected:
  StatusOr<Invocation> Parse(std::vector<std::string> args) {
    args.insert(args.begin(), "furrowd");
    std::vector<const char*> argv;
    for (const auto& arg : args) argv.push_back(arg.c_str());
    return ParseInvocation(static_cast<int>(argv.size()), argv.data(),
                           [this](const char* name) -> const char* {
                             auto it = env_.find(name);
                             return it == env_.end() ? nullptr : it->second.c_str();
                           });
  }
  std::string WriteConfig(const std::string& text) {
    const std::string path = ::testing::TempDir() + "furrowd-config-" + std::to_string(::getpid()) +
                             "-" + std::to_string(files_++) + ".toml";
    std::ofstream(path) << text;
    written_.push_back(path);
    return path;
  }
  void TearDown() override {
    for (const auto& path : written_) std::remove(path.c_str());
  }

  std::map<std::string, std::string> env_;
  std::vector<std::string> written_;
  int files_ = 0;
};

TEST_F(ConfigTest, DefaultsServe) {
  auto inv = Parse({});
  ASSERT_TRUE(inv.ok()) << inv.status().ToString();
  EXPECT_EQ(inv->command, Command::kServe);
  const ServerConfig& c = inv->config;
  EXPECT_EQ(c.listen, "127.0.0.1:8080");
  EXPECT_EQ(c.data_dir, "./furrow-data");
  EXPECT_EQ(c.DatabasePath(), "./furrow-data/furrow.db");
  EXPECT_EQ(c.threads, 4);
  EXPECT_EQ(c.max_body_bytes, 4 * 1024 * 1024);
  EXPECT_EQ(c.header_timeout_s, 10);
  EXPECT_EQ(c.idle_timeout_s, 60);
  EXPECT_EQ(c.drain_timeout_s, 10);
  EXPECT_EQ(c.sync, "normal");
  EXPECT_EQ(c.Level(), LogLevel::kInfo);
  const HttpServerOptions options = c.ServerOptions();
  EXPECT_EQ(options.host, "127.0.0.1");
  EXPECT_EQ(options.port, 8080);
  EXPECT_EQ(options.threads, 4);
}

TEST_F(ConfigTest, SessionLifetimeHasADefaultAFlagAnEnvironmentVariableAndBounds) {
  EXPECT_EQ(Parse({})->config.session_lifetime_s, 12 * 3600);
  EXPECT_EQ(Parse({"--session-lifetime-s", "600"})->config.session_lifetime_s, 600);
  env_["FURROW_SESSION_LIFETIME_S"] = "900";
  EXPECT_EQ(Parse({})->config.session_lifetime_s, 900);
  EXPECT_EQ(
      Parse({"--config", WriteConfig("session-lifetime-s = 120\n")})->config.session_lifetime_s,
      900);  // the environment over the file
  env_.clear();
  for (const char* bad : {"0", "59", "-1", "31708801", "12h"}) {
    auto inv = Parse({"--session-lifetime-s", bad});
    EXPECT_FALSE(inv.ok()) << bad;
    if (!inv.ok()) {
      EXPECT_NE(inv.status().message().find("session-lifetime-s"), std::string::npos)
          << inv.status().message();
    }
  }
  EXPECT_NE(Parse({"--help"})->help_text.find("FURROW_SESSION_LIFETIME_S"), std::string::npos);
}

TEST_F(ConfigTest, ResumeOverlapHasADefaultAFlagAnEnvironmentVariableAndBounds) {
  EXPECT_EQ(Parse({})->config.resume_overlap_m, FleetManagerOptions{}.resume_overlap_m);
  EXPECT_EQ(Parse({"--resume-overlap-m", "0"})->config.resume_overlap_m, 0);
  env_["FURROW_RESUME_OVERLAP_M"] = "1.25";
  EXPECT_EQ(Parse({})->config.resume_overlap_m, 1.25);
  EXPECT_EQ(Parse({"--config", WriteConfig("resume-overlap-m = 2\n")})->config.resume_overlap_m,
            1.25);  // the environment over the file
  env_.clear();
  for (const char* bad : {"-0.1", "1001", "nan", "half"}) {
    auto inv = Parse({"--resume-overlap-m", bad});
    EXPECT_FALSE(inv.ok()) << bad;
    if (!inv.ok()) {
      EXPECT_NE(inv.status().message().find("resume-overlap-m"), std::string::npos)
          << inv.status().message();
    }
  }
}

TEST_F(ConfigTest, PrecedenceIsFlagThenEnvironmentThenFileThenDefault) {
  const std::string file = WriteConfig(
      "listen = \"127.0.0.1:1111\"\nthreads = 3\nidle-timeout-s = 7\nsync = \"full\"\n");
  env_["FURROW_LISTEN"] = "127.0.0.1:2222";
  env_["FURROW_THREADS"] = "5";
  auto inv = Parse({"--config", file, "--listen", "127.0.0.1:3333"});
  ASSERT_TRUE(inv.ok()) << inv.status().ToString();
  const ServerConfig& c = inv->config;
  EXPECT_EQ(c.listen, "127.0.0.1:3333");  // flag over environment and file
  EXPECT_EQ(c.threads, 5);                // environment over file
  EXPECT_EQ(c.idle_timeout_s, 7);         // file over default
  EXPECT_EQ(c.sync, "full");
  EXPECT_EQ(c.drain_timeout_s, 10);  // default
  EXPECT_EQ(c.config_file, file);
}

TEST_F(ConfigTest, ConfigFileCanComeFromTheEnvironment) {
  env_["FURROW_CONFIG"] = WriteConfig("data-dir = \"/srv/furrow\"\n");
  auto inv = Parse({"--listen=127.0.0.1:0"});
  ASSERT_TRUE(inv.ok()) << inv.status().ToString();
  EXPECT_EQ(inv->config.data_dir, "/srv/furrow");
  EXPECT_EQ(inv->config.ServerOptions().port, 0);
}

TEST_F(ConfigTest, IpV6ListenAddress) {
  auto inv = Parse({"--listen", "[::1]:9000"});
  ASSERT_TRUE(inv.ok()) << inv.status().ToString();
  EXPECT_EQ(inv->config.ServerOptions().host, "::1");
  EXPECT_EQ(inv->config.ServerOptions().port, 9000);
}

TEST_F(ConfigTest, BadValuesAreErrors) {
  const std::vector<std::vector<std::string>> bad = {
      {"--listen", "localhost"},
      {"--listen", "127.0.0.1:99999"},
      {"--listen", "::1:80"},
      {"--threads", "0"},
      {"--threads", "many"},
      {"--max-body-bytes", "-5"},
      {"--header-timeout-s", "0"},
      {"--sync", "sometimes"},
      {"--log-level", "loud"},
      {"--no-such-option"},
      {"--data-dir", ""},
      {"token"},
      {"token", "create"},
      {"token", "create", "--role", "root"},
      {"backup"},
      {"--config", "/nonexistent/furrowd.toml"},
  };
  for (const auto& args : bad) {
    auto inv = Parse(args);
    EXPECT_FALSE(inv.ok()) << args[0] << (args.size() > 1 ? " " + args[1] : "");
    if (!inv.ok()) {
      EXPECT_FALSE(inv.status().message().empty());
    }
  }
}

TEST_F(ConfigTest, BadEnvironmentValueNamesTheVariable) {
  env_["FURROW_THREADS"] = "zero";
  auto inv = Parse({});
  ASSERT_FALSE(inv.ok());
  EXPECT_NE(inv.status().message().find("FURROW_THREADS"), std::string::npos)
      << inv.status().message();
}

TEST_F(ConfigTest, BadConfigFileIsAnError) {
  auto unknown = Parse({"--config", WriteConfig("listne = \"127.0.0.1:1\"\n")});
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("listne"), std::string::npos)
      << unknown.status().message();
  auto bad_value = Parse({"--config", WriteConfig("threads = -2\n")});
  EXPECT_FALSE(bad_value.ok());
}

TEST_F(ConfigTest, DdsSecurityFolderByFlagEnvironmentOrFile) {
  auto defaults = Parse({});
  ASSERT_TRUE(defaults.ok());
  EXPECT_EQ(defaults->config.dds_security, "");  // off
  const std::string flag_dir = ::testing::TempDir();
  const std::string env_dir = std::filesystem::temp_directory_path().string();
  auto by_flag = Parse({"--dds-security", flag_dir});
  ASSERT_TRUE(by_flag.ok()) << by_flag.status().ToString();
  EXPECT_EQ(by_flag->config.dds_security, flag_dir);
  env_["FURROW_DDS_SECURITY"] = env_dir;
  auto by_env = Parse({});
  ASSERT_TRUE(by_env.ok()) << by_env.status().ToString();
  EXPECT_EQ(by_env->config.dds_security, env_dir);
  auto flag_wins = Parse({"--dds-security", flag_dir});
  ASSERT_TRUE(flag_wins.ok());
  EXPECT_EQ(flag_wins->config.dds_security, flag_dir);
  env_.clear();
  auto by_file = Parse({"--config", WriteConfig("dds-security = \"" + flag_dir + "\"\n")});
  ASSERT_TRUE(by_file.ok()) << by_file.status().ToString();
  EXPECT_EQ(by_file->config.dds_security, flag_dir);
}

TEST_F(ConfigTest, DdsSecurityFolderMustExist) {
  auto missing = Parse({"--dds-security", "/nonexistent/furrow-certs"});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("/nonexistent/furrow-certs"), std::string::npos)
      << missing.status().message();
  const std::string file = WriteConfig("");  // a file is no folder
  EXPECT_FALSE(Parse({"--dds-security", file}).ok());
  env_["FURROW_DDS_SECURITY"] = "/nonexistent/furrow-certs";
  auto from_env = Parse({});
  ASSERT_FALSE(from_env.ok());
  EXPECT_NE(from_env.status().message().find("FURROW_DDS_SECURITY"), std::string::npos)
      << from_env.status().message();
}

TEST_F(ConfigTest, PreAuthenticationLimitsByFlagAndEnvironment) {
  env_["FURROW_MAX_STREAMS_PER_ADDRESS"] = "7";
  auto inv = Parse({"--max-connections-per-address", "5", "--max-connections-per-token", "4",
                    "--unauthenticated-idle-timeout-s", "2.5", "--max-streams-per-token", "3",
                    "--unauthenticated-max-body-bytes", "100"});
  ASSERT_TRUE(inv.ok()) << inv.status().ToString();
  const ServerConfig& c = inv->config;
  EXPECT_EQ(c.max_streams_per_token, 3);
  EXPECT_EQ(c.max_streams_per_address, 7);
  const HttpServerOptions options = c.ServerOptions();
  EXPECT_EQ(options.max_connections_per_address, 5);
  EXPECT_EQ(options.max_connections_per_token, 4);
  EXPECT_EQ(options.unauthenticated_idle_timeout_s, 2.5);
  EXPECT_EQ(options.unauthenticated_max_body_bytes, 100u);
  for (const char* bad : {"--max-connections-per-address=0", "--max-connections-per-token=0",
                          "--max-streams-per-token=0", "--unauthenticated-idle-timeout-s=0"}) {
    EXPECT_FALSE(Parse({bad}).ok()) << bad;
  }
}

TEST_F(ConfigTest, HelpDocumentsEveryOptionAndItsEnvironmentVariable) {
  auto inv = Parse({"--help"});
  ASSERT_TRUE(inv.ok()) << inv.status().ToString();
  EXPECT_EQ(inv->command, Command::kHelp);
  for (const char* text :
       {"--listen", "FURROW_LISTEN", "--data-dir", "--threads", "--max-body-bytes",
        "--max-header-bytes", "--header-timeout-s", "--idle-timeout-s", "--body-timeout-s",
        "--drain-timeout-s", "--sync", "--log-level", "--config", "FURROW_CONFIG", "--dds-security",
        "FURROW_DDS_SECURITY", "token create", "backup",
        "flag > environment > config file > default"}) {
    EXPECT_NE(inv->help_text.find(text), std::string::npos) << text;
  }
}

// deploy/furrowd.example.conf lists every option, commented out: "# key = default", or
// "#key = example" for one that is off by default.
TEST_F(ConfigTest, ExampleConfigFileUncommentedGivesTheDefaults) {
  std::ifstream in(std::string(FURROW_SOURCE_DIR) + "/deploy/furrowd.example.conf");
  ASSERT_TRUE(in.good());
  std::string text;
  std::set<std::string> keys;
  for (std::string line; std::getline(in, line);) {
    const std::size_t equals = line.find(" = ");
    if (line.rfind("#", 0) != 0 || equals == std::string::npos) continue;
    const std::size_t start = line.rfind("# ", 0) == 0 ? 2 : 1;
    const std::string key = line.substr(start, equals - start);
    if (key.find(' ') != std::string::npos) continue;  // prose
    keys.insert(key);
    if (start == 2) text += line.substr(2) + "\n";
  }
  const std::vector<std::string> options = ConfigFileKeys();
  EXPECT_EQ(keys, std::set<std::string>(options.begin(), options.end()));
  auto from_file = Parse({"--config", WriteConfig(text)});
  ASSERT_TRUE(from_file.ok()) << from_file.status().ToString();
  auto defaults = Parse({});
  ASSERT_TRUE(defaults.ok());
  const ServerConfig& a = from_file->config;
  const ServerConfig& b = defaults->config;
  EXPECT_EQ(a.listen, b.listen);
  EXPECT_EQ(a.data_dir, b.data_dir);
  EXPECT_EQ(a.threads, b.threads);
  EXPECT_EQ(a.max_body_bytes, b.max_body_bytes);
  EXPECT_EQ(a.max_header_bytes, b.max_header_bytes);
  EXPECT_EQ(a.header_timeout_s, b.header_timeout_s);
  EXPECT_EQ(a.idle_timeout_s, b.idle_timeout_s);
  EXPECT_EQ(a.body_timeout_s, b.body_timeout_s);
  EXPECT_EQ(a.drain_timeout_s, b.drain_timeout_s);
  EXPECT_EQ(a.max_connections, b.max_connections);
  EXPECT_EQ(a.max_connections_per_address, b.max_connections_per_address);
  EXPECT_EQ(a.max_connections_per_token, b.max_connections_per_token);
  EXPECT_EQ(a.worker_threads, b.worker_threads);
  EXPECT_EQ(a.heavy_queue, b.heavy_queue);
  EXPECT_EQ(a.heavy_per_token, b.heavy_per_token);
  EXPECT_EQ(a.dds_profile, b.dds_profile);
  EXPECT_EQ(a.domain, b.domain);
  EXPECT_EQ(a.robot_lease_s, b.robot_lease_s);
  EXPECT_EQ(a.dispatch_resend_s, b.dispatch_resend_s);
  EXPECT_EQ(a.robot_lost_grace_s, b.robot_lost_grace_s);
  EXPECT_EQ(a.resume_overlap_m, b.resume_overlap_m);
  EXPECT_EQ(a.session_lifetime_s, b.session_lifetime_s);
  EXPECT_EQ(a.unauthenticated_idle_timeout_s, b.unauthenticated_idle_timeout_s);
  EXPECT_EQ(a.unauthenticated_max_body_bytes, b.unauthenticated_max_body_bytes);
  EXPECT_EQ(a.max_streams_per_token, b.max_streams_per_token);
  EXPECT_EQ(a.max_streams_per_address, b.max_streams_per_address);
  EXPECT_EQ(a.sync, b.sync);
  EXPECT_EQ(a.log_level, b.log_level);
}

// The files' contents are checked by the TLS tests (tls_test.cc); here the flags' plumbing.
TEST_F(ConfigTest, TlsCertificateAndKeyComeTogetherFromAnySource) {
  const std::string file = WriteConfig("");  // any existing file passes the existence check
  env_["FURROW_TLS_CERT"] = file;
  auto env_cert_only = Parse({});
  ASSERT_FALSE(env_cert_only.ok());
  EXPECT_NE(env_cert_only.status().message().find("--tls-cert and --tls-key go together"),
            std::string::npos)
      << env_cert_only.status().message();
  env_.clear();
  auto key_in_file = Parse({"--config", WriteConfig("tls-key = \"" + file + "\"\n")});
  ASSERT_FALSE(key_in_file.ok());
  EXPECT_NE(key_in_file.status().message().find("go together"), std::string::npos);
  auto missing = Parse({"--tls-cert", file + ".missing", "--tls-key", file});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("--tls-cert"), std::string::npos);
  // Subcommands do not serve: the files are not loaded, so the empty file passes.
  auto backup = Parse({"--tls-cert", file, "--tls-key", file, "backup", "--to", "copy.db"});
  ASSERT_TRUE(backup.ok()) << backup.status().ToString();
  EXPECT_EQ(backup->config.tls_cert, file);
  auto serve = Parse({"--tls-cert", file, "--tls-key", file});
  ASSERT_FALSE(serve.ok());
  EXPECT_NE(serve.status().message().find("cannot load the TLS certificate " + file),
            std::string::npos)
      << serve.status().message();
  auto defaults = Parse({});
  ASSERT_TRUE(defaults.ok());
  EXPECT_FALSE(defaults->config.ServerOptions().tls());
}

TEST_F(ConfigTest, TokenCreateSubcommand) {
  auto inv = Parse({"token", "create", "--role", "operator", "--name", "ci", "--data-dir", "/d"});
  ASSERT_TRUE(inv.ok()) << inv.status().ToString();
  EXPECT_EQ(inv->command, Command::kTokenCreate);
  EXPECT_EQ(inv->token_role, "operator");
  EXPECT_EQ(inv->token_name, "ci");
  EXPECT_EQ(inv->config.DatabasePath(), "/d/furrow.db");
  EXPECT_EQ(inv->token_db, "");
  auto with_db = Parse({"token", "create", "--role", "admin", "--db", "/x/y.db"});
  ASSERT_TRUE(with_db.ok()) << with_db.status().ToString();
  EXPECT_EQ(with_db->token_db, "/x/y.db");
  EXPECT_EQ(with_db->token_name, "cli");
}

TEST_F(ConfigTest, RobotEnrollAndRevokeSubcommands) {
  const std::string dir = ::testing::TempDir();  // --dds-security must name an existing folder
  env_["FURROW_DDS_SECURITY"] = dir;
  auto enroll = Parse({"robot", "enroll", "r3"});
  ASSERT_TRUE(enroll.ok()) << enroll.status().ToString();
  EXPECT_EQ(enroll->command, Command::kRobotEnroll);
  EXPECT_EQ(enroll->robot_id, "r3");
  EXPECT_EQ(enroll->config.dds_security, dir);
  EXPECT_EQ(enroll->enroll.days, fleet::EnrollOptions{}.days);
  EXPECT_FALSE(enroll->enroll.force);
  auto forced = Parse({"robot", "enroll", "r3", "--days", "30", "--force"});
  ASSERT_TRUE(forced.ok()) << forced.status().ToString();
  EXPECT_EQ(forced->enroll.days, 30);
  EXPECT_TRUE(forced->enroll.force);
  auto revoke = Parse({"robot", "revoke", "r3"});
  ASSERT_TRUE(revoke.ok()) << revoke.status().ToString();
  EXPECT_EQ(revoke->command, Command::kRobotRevoke);
  EXPECT_EQ(revoke->robot_id, "r3");
  for (const std::vector<std::string>& bad : std::vector<std::vector<std::string>>{
           {"robot"}, {"robot", "enroll"}, {"robot", "enroll", "r3", "--days", "0"}}) {
    EXPECT_FALSE(Parse(bad).ok()) << bad.size();
  }
  env_.erase("FURROW_DDS_SECURITY");
  auto no_folder = Parse({"robot", "revoke", "r3"});
  ASSERT_FALSE(no_folder.ok());
  EXPECT_NE(no_folder.status().message().find("--dds-security"), std::string::npos);
}

TEST_F(ConfigTest, BackupSubcommand) {
  env_["FURROW_DATA_DIR"] = "/var/lib/furrow";
  auto inv = Parse({"backup", "--to", "/tmp/copy.db"});
  ASSERT_TRUE(inv.ok()) << inv.status().ToString();
  EXPECT_EQ(inv->command, Command::kBackup);
  EXPECT_EQ(inv->backup_to, "/tmp/copy.db");
  EXPECT_EQ(inv->config.DatabasePath(), "/var/lib/furrow/furrow.db");
}

// `furrowd openapi` takes the serving flags: --web-dir decides the dashboard's routes in it.
TEST_F(ConfigTest, OpenApiSubcommandTakesTheServingFlags) {
  auto inv = Parse({"--web-dir", "/srv/web", "openapi"});
  ASSERT_TRUE(inv.ok()) << inv.status().ToString();
  EXPECT_EQ(inv->command, Command::kOpenApi);
  EXPECT_EQ(inv->config.web_dir, "/srv/web");
  EXPECT_FALSE(Parse({"openapi", "extra"}).ok());
}

}  // namespace
}  // namespace furrow::server
