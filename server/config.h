// furrowd's configuration: command-line flags, FURROW_* environment variables and an optional
// TOML/INI config file (CLI11), and the subcommands `token create`, `backup` and
// `robot enroll|revoke`.
//
// Contract: every option has a flag (--listen), an environment variable (FURROW_LISTEN) and a
// config-file key (listen = "..."); precedence is flag > environment > config file > default.
// The config file is named by --config or FURROW_CONFIG; a missing file, an unknown key or a
// bad value anywhere is an error. ParseInvocation never throws and never prints: the caller
// prints the help text or the error (and exits 2 on errors).
#pragma once

#include <cstdint>
#include <cstdlib>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "api/service.h"
#include "dds/robot_certificates.h"
#include "engine/status.h"
#include "server/fleet_manager.h"
#include "server/http_server.h"
#include "server/log.h"

namespace furrow::server {

// The web dir compiled in (FURROW_WEB_DIR: the source tree's server/web unless the build set
// an install location).
std::string DefaultWebDir();

// The keys a config file may hold: every option's flag without its dashes (--config excluded).
std::vector<std::string> ConfigFileKeys();

struct ServerConfig {
  std::string listen = "127.0.0.1:8080";   // HOST:PORT, IPv6 as [::1]:8080; port 0 = ephemeral
  std::string data_dir = "./furrow-data";  // holds furrow.db and admin.token
  int threads = 4;
  int64_t max_body_bytes = 4 * 1024 * 1024;
  int64_t max_header_bytes = 16 * 1024;
  double header_timeout_s = 10;
  double idle_timeout_s = 60;
  double body_timeout_s = 30;
  double drain_timeout_s = 10;
  int max_connections = 1024;  // served at once; beyond, 503 and close
  int max_connections_per_address = HttpServerOptions{}.max_connections_per_address;
  int max_connections_per_token = HttpServerOptions{}.max_connections_per_token;
  double unauthenticated_idle_timeout_s = HttpServerOptions{}.unauthenticated_idle_timeout_s;
  int64_t unauthenticated_max_body_bytes =
      static_cast<int64_t>(HttpServerOptions{}.unauthenticated_max_body_bytes);
  int max_streams_per_token = api::ServiceOptions{}.max_streams_per_token;
  int max_streams_per_address = api::ServiceOptions{}.max_streams_per_address;
  // The worker pool of heavy requests (server/worker_pool.h states the defaults).
  int worker_threads = WorkerPoolOptions{}.threads;
  int heavy_queue = WorkerPoolOptions{}.max_queued;
  int heavy_per_token = WorkerPoolOptions{}.max_per_caller;
  std::string sync = "normal";  // SQLite synchronous: "normal" or "full"
  std::string log_level = "info";
  // Fleet link (dds/participant.h): "loopback" or a Fast DDS XML profiles file; DDS domain.
  std::string dds_profile = "loopback";
  int domain = 0;
  // DDS Security: the folder of deploy/dds-security/make-certs.sh ("" = off); furrowd
  // authenticates as "furrowd" from it (dds/participant.h).
  std::string dds_security;
  // HTTPS: PEM certificate chain and private key, both or neither ("" = plain HTTP).
  std::string tls_cert;
  std::string tls_key;
  // A robot silent this long is offline; robots must offer a liveliness lease at most this.
  double robot_lease_s = 2;
  double dispatch_resend_s = 1;  // period of re-sending an unacknowledged order or command
  // A robot offline (or not seen since the start) this long loses its active run (aborted).
  double robot_lost_grace_s = FleetManagerOptions{}.robot_lost_grace_s;
  // A resumed run starts this far before the last confirmed position of the run it resumes.
  double resume_overlap_m = FleetManagerOptions{}.resume_overlap_m;
  // The dashboard's files; by default those of the source tree furrowd was built from.
  std::string web_dir = DefaultWebDir();
  // A browser's sign-in lasts this long (a working day), whatever it does meanwhile.
  int64_t session_lifetime_s = 12 * 3600;
  std::string config_file;  // the file read, "" when none

  std::string DatabasePath() const { return data_dir + "/furrow.db"; }
  std::string AdminTokenPath() const { return data_dir + "/admin.token"; }
  // Valid only for a config that ParseInvocation accepted.
  HttpServerOptions ServerOptions() const;  // without the worker pool
  WorkerPoolOptions WorkerOptions() const;
  LogLevel Level() const;
};

// kOpenApi: print the OpenAPI document furrowd would serve with this configuration.
enum class Command { kServe, kHelp, kTokenCreate, kBackup, kRobotEnroll, kRobotRevoke, kOpenApi };

struct Invocation {
  Command command = Command::kServe;
  ServerConfig config;
  std::string help_text;  // kHelp: what to print on stdout
  // kTokenCreate
  std::string token_role;  // "viewer", "operator" or "admin" (storage::ParseRole accepts it)
  std::string token_name = "cli";
  std::string token_db;  // --db; empty: the data dir's database
  // kBackup
  std::string backup_to;
  // kRobotEnroll, kRobotRevoke: in the folder config.dds_security
  std::string robot_id;
  fleet::EnrollOptions enroll;  // kRobotEnroll: --days, --force
};

// Returns the value of an environment variable, or nullptr when it is unset.
using EnvLookup = std::function<const char*(const char* name)>;

// Parses argv (argv[0] is the program name). Errors are kInvalidArgument with a one-paragraph
// message for the user naming the option (and the environment variables that were applied).
StatusOr<Invocation> ParseInvocation(int argc, const char* const* argv,
                                     const EnvLookup& env = std::getenv);

// Splits "HOST:PORT" ("[v6]:PORT"); kInvalidArgument when malformed.
StatusOr<std::pair<std::string, uint16_t>> ParseListen(const std::string& listen);

}  // namespace furrow::server
