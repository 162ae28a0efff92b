// furrowd: parses the configuration, opens the store, starts the fleet manager and its DDS link,
// serves HTTP (or HTTPS) until SIGTERM/SIGINT (SIGHUP reloads the TLS certificate and the DDS
// Security folder), then stops in dependency order: the HTTP server (requests in flight finish,
// event streams end), the fleet manager, the link, and the store (which flushes the telemetry
// writer). `robot enroll|revoke` change the security folder.
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include "api/service.h"
#include "dds/fleet_link.h"
#include "dds/robot_certificates.h"
#include "server/config.h"
#include "server/fleet_manager.h"
#include "server/http_server.h"
#include "server/log.h"
#include "storage/store.h"

namespace furrow::server {
namespace {

std::string OctalMode(mode_t mode) {
  char text[8];
  std::snprintf(text, sizeof text, "%04o", static_cast<unsigned>(mode));
  return text;
}

storage::StoreOptions StoreOptionsFor(const ServerConfig& config, const std::string& path) {
  storage::StoreOptions options;
  options.path = path;
  options.synchronous_full = config.sync == "full";
  // One per I/O and worker thread: reads never queue.
  options.read_connections = config.threads + config.worker_threads;
  return options;
}

// The service's options that the configuration decides (the routes served among them: the
// dashboard's when web_dir is set); Serve() adds the store, the fleet and the worker metrics.
api::ServiceOptions ServiceOptionsFor(const ServerConfig& config) {
  api::ServiceOptions options;
  options.web_dir = config.web_dir;
  options.session_lifetime_s = config.session_lifetime_s;
  options.max_streams_per_token = config.max_streams_per_token;
  options.max_streams_per_address = config.max_streams_per_address;
  return options;
}

// Creates the data dir with mode 0700: it holds the database and the admin token. An existing
// one that its group or others may write to is set to 0700, with a warning: there another user
// could replace furrow.db, or plant a link where the admin token is written.
Status MakeDataDir(const std::string& dir, Logger& logger) {
  std::error_code ec;
  const std::filesystem::path path(dir);
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST) {
    return Status::Internal("cannot create the data dir " + dir + ": " + std::strerror(errno));
  }
  struct stat info {};
  if (::stat(dir.c_str(), &info) != 0 || !S_ISDIR(info.st_mode)) {
    return Status::Internal("the data dir " + dir + " is not a directory");
  }
  const mode_t mode = info.st_mode & 07777;
  if ((mode & (S_IWGRP | S_IWOTH)) != 0) {
    if (::chmod(dir.c_str(), 0700) != 0) {
      return Status::Internal("the data dir " + dir + " has mode " + OctalMode(mode) +
                              " and cannot be set to 0700: " + std::strerror(errno));
    }
    logger.Log(LogLevel::kWarn, "data_dir_mode_fixed",
               {{"data_dir", dir},
                {"old_mode", OctalMode(mode)},
                {"new_mode", "0700"},
                {"detail", "other users could write to the data dir; furrowd set it to 0700"}});
  }
  return Status::Ok();
}

int Fail(Logger& logger, const std::string& what, const Status& status) {
  logger.Log(LogLevel::kError, "fatal", {{"step", what}, {"error", status.ToString()}});
  return 1;
}

// The sign-in link with the admin token created on this start, once on stdout: the JSON log
// never carries tokens, and stdout is the operator's terminal (under systemd, the journal, which
// then holds the token like DATA_DIR/admin.token does; revoke it after making other tokens).
void PrintDashboardLink(std::string address, const std::string& token_path, bool tls) {
  std::ifstream in(token_path);
  std::string token;
  if (!std::getline(in, token) || token.empty()) return;
  // A wildcard address is not one a browser can open; this host's loopback is.
  if (address.rfind("0.0.0.0:", 0) == 0) address.replace(0, 7, "127.0.0.1");
  if (address.rfind("[::]:", 0) == 0) address.replace(0, 4, "[::1]");
  std::printf("dashboard: %s://%s/login?token=%s\n", tls ? "https" : "http", address.c_str(),
              token.c_str());
  std::fflush(stdout);
}

// SIGHUP, the fleet link's part: with DDS Security, its participant is made again from the
// folder, so that a revoked robot's session ends and its certificate is refused from then on.
void ReloadFleetLink(const ServerConfig& config, fleet::FleetLink& link, Logger& logger) {
  if (config.dds_security.empty()) return;  // nothing of the link is read from files
  if (Status status = link.Reload(); !status.ok()) {
    logger.Log(LogLevel::kError, "fleet_link_reload_failed",
               {{"error", status.ToString()},
                {"detail", "no fleet link until a reload succeeds: fix the folder, send SIGHUP"}});
    return;
  }
  logger.Lifecycle("fleet_link_reloaded", {{"dds_security", config.dds_security},
                                           {"rejoin_s", fleet::kRejoinAfterReloadS}});
}

// SIGHUP, the server's part: new connections get the files' certificate and key; on failure the
// old ones stay.
void ReloadTls(const ServerConfig& config, HttpServer& server, Logger& logger) {
  if (config.tls_cert.empty()) return;  // plain HTTP: no files to read
  if (Status status = server.ReloadTls(); !status.ok()) {
    logger.Log(LogLevel::kError, "tls_reload_failed",
               {{"error", status.message()}, {"detail", "still serving the previous certificate"}});
    return;
  }
  logger.Log(LogLevel::kInfo, "tls_reloaded",
             {{"tls_cert", config.tls_cert}, {"tls_key", config.tls_key}});
}

// SIGHUP: the files furrowd serves from are read again; nothing else changes.
void Reload(const ServerConfig& config, HttpServer& server, fleet::FleetLink& link,
            Logger& logger) {
  if (config.tls_cert.empty() && config.dds_security.empty()) {
    logger.Log(LogLevel::kInfo, "reload_skipped",
               {{"detail",
                 "SIGHUP reloads the TLS certificate and the DDS Security folder; "
                 "this furrowd uses neither"}});
    return;
  }
  logger.Lifecycle("reload", {{"signal", "SIGHUP"}});
  ReloadTls(config, server, logger);
  ReloadFleetLink(config, link, logger);
}

int Serve(const ServerConfig& config) {
  Logger logger(config.Level());
  // Blocked before any thread starts, so that every thread inherits the mask and the signals
  // reach only the sigwait() below.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  // A closed stderr pipe must not kill the daemon.
  signal(SIGPIPE, SIG_IGN);

  if (Status status = MakeDataDir(config.data_dir, logger); !status.ok()) {
    return Fail(logger, "data_dir", status);
  }
  auto store = storage::Store::Open(StoreOptionsFor(config, config.DatabasePath()));
  if (!store.ok()) return Fail(logger, "open_store", store.status());
  auto created = api::EnsureAdminToken(**store, config.AdminTokenPath());
  if (!created.ok()) return Fail(logger, "admin_token", created.status());
  if (*created)
    logger.Log(LogLevel::kInfo, "admin_token_created", {{"path", config.AdminTokenPath()}});

  FleetManagerOptions fleet_options;
  fleet_options.store = store->get();
  fleet_options.logger = &logger;
  fleet_options.dispatch_resend_s = config.dispatch_resend_s;
  fleet_options.robot_lost_grace_s = config.robot_lost_grace_s;
  fleet_options.resume_overlap_m = config.resume_overlap_m;
  fleet_options.dds_security_dir = config.dds_security;
  auto fleet_manager = FleetManager::Create(fleet_options);
  if (!fleet_manager.ok()) return Fail(logger, "fleet_manager", fleet_manager.status());
  fleet::DdsOptions dds_options;
  dds_options.profile = config.dds_profile;
  dds_options.domain = config.domain;
  dds_options.participant_name = "furrowd";
  dds_options.liveliness_lease_s = config.robot_lease_s;
  dds_options.security_dir = config.dds_security;
  fleet::FleetLinkCallbacks link_callbacks = (*fleet_manager)->LinkCallbacks();
  link_callbacks.on_rejected = [&logger](const fleet::RejectedSample& rejected) {
    logger.Log(LogLevel::kWarn, "fleet_sample_rejected",
               {{"topic", rejected.topic},
                {"robot_id", rejected.claimed_robot_id},
                {"writer_partitions", rejected.writer_partitions},
                {"rejected_count", rejected.rejected_count},
                {"detail", "a robot may speak only for itself: partition robot.<its id>"}});
  };
  auto link = fleet::FleetLink::Create(dds_options, std::move(link_callbacks));
  if (!link.ok()) return Fail(logger, "fleet_link", link.status());
  (*fleet_manager)->Start(link->get());

  auto workers = WorkerPool::Start(config.WorkerOptions());
  if (!workers.ok()) {
    (*fleet_manager)->Stop();
    return Fail(logger, "worker_pool", workers.status());
  }
  api::ServiceOptions service_options = ServiceOptionsFor(config);
  service_options.extra_metrics = [pool = workers->get()] { return pool->MetricsText(); };
  service_options.store = store->get();
  service_options.fleet = fleet_manager->get();
  std::error_code web_dir_error;
  if (!std::filesystem::is_regular_file(config.web_dir + "/index.html", web_dir_error)) {
    logger.Log(LogLevel::kWarn, "web_dir_missing",
               {{"web_dir", config.web_dir}, {"detail", "no index.html: / answers 404"}});
  }
  std::unique_ptr<api::Service> service = api::NewService(service_options);
  RequestLog handler(service.get(), &logger);
  HttpServerOptions server_options = config.ServerOptions();
  server_options.workers = workers->get();
  auto server = HttpServer::Start(server_options, &handler);
  if (!server.ok()) {
    (*fleet_manager)->Stop();  // before the link goes: the manager's worker sends on it
    return Fail(logger, "listen", server.status());
  }
  logger.Lifecycle("listening", {{"address", (*server)->address()},
                                 {"data_dir", config.data_dir},
                                 {"threads", config.threads},
                                 {"tls", !config.tls_cert.empty()},
                                 {"worker_threads", config.worker_threads},
                                 {"dds_profile", config.dds_profile},
                                 {"dds_security", !config.dds_security.empty()},
                                 {"domain", config.domain}});
  if (*created) {
    PrintDashboardLink((*server)->address(), config.AdminTokenPath(), !config.tls_cert.empty());
  }

  int signal_number = 0;
  for (;;) {
    sigwait(&signals, &signal_number);
    if (signal_number != SIGHUP) break;
    Reload(config, **server, **link, logger);
  }
  logger.Lifecycle("shutdown", {{"signal", signal_number == SIGINT ? "SIGINT" : "SIGTERM"},
                                {"drain_timeout_s", config.drain_timeout_s}});
  (*server)->Stop();
  (*workers)->Stop();  // idle by now: the server waited for its heavy requests
  service.reset();
  (*fleet_manager)->Stop();  // no more link callbacks reach it, no more sends
  link->reset();
  fleet_manager->reset();
  store->reset();  // flushes the telemetry writer and closes the database
  logger.Lifecycle("stopped");
  return 0;
}

// Opens an existing database; a missing file is an error rather than a new empty database
// (a token in a database the daemon never uses would be a silent mistake).
StatusOr<std::unique_ptr<storage::Store>> OpenExisting(const ServerConfig& config,
                                                       const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return Status::NotFound("no database at " + path +
                            " (start furrowd once with this data dir, or pass the right path)");
  }
  return storage::Store::Open(StoreOptionsFor(config, path));
}

int TokenCreate(const Invocation& inv) {
  const std::string path = inv.token_db.empty() ? inv.config.DatabasePath() : inv.token_db;
  auto store = OpenExisting(inv.config, path);
  if (!store.ok()) {
    std::fprintf(stderr, "furrowd: %s\n", store.status().message().c_str());
    return 1;
  }
  const storage::Role role = storage::ParseRole(inv.token_role).value_or(storage::Role::kViewer);
  auto token = api::CreateToken(**store, role, inv.token_name);
  if (!token.ok()) {
    std::fprintf(stderr, "furrowd: %s\n", token.status().ToString().c_str());
    return 1;
  }
  std::printf("%s\n", token->c_str());
  std::fprintf(stderr, "created %s token '%s' in %s; it is shown only this once\n",
               storage::RoleName(role), inv.token_name.c_str(), path.c_str());
  return 0;
}

int Backup(const Invocation& inv) {
  auto store = OpenExisting(inv.config, inv.config.DatabasePath());
  if (!store.ok()) {
    std::fprintf(stderr, "furrowd: %s\n", store.status().message().c_str());
    return 1;
  }
  if (Status status = (*store)->Backup(inv.backup_to); !status.ok()) {
    std::fprintf(stderr, "furrowd: backup failed: %s\n", status.ToString().c_str());
    return 1;
  }
  std::fprintf(stderr, "backed up %s to %s\n", inv.config.DatabasePath().c_str(),
               inv.backup_to.c_str());
  return 0;
}

// The document of the service Serve() would run: built from the same route table, without a
// database (a service's document needs none) and without a socket.
int PrintOpenApi(const Invocation& inv) {
  const std::unique_ptr<api::Service> service = api::NewService(ServiceOptionsFor(inv.config));
  std::fputs(service->OpenApiDocument().c_str(), stdout);
  std::fputc('\n', stdout);
  return std::fflush(stdout) == 0 ? 0 : 1;
}

// Usage errors (a bad id, an enrolled robot, a folder without its CAs, nothing to revoke): 2.
int CertificateFailure(const char* what, const Status& status) {
  std::fprintf(stderr, "furrowd: robot %s failed: %s\n", what, status.message().c_str());
  const bool usage =
      status.code() == StatusCode::kInvalidArgument || status.code() == StatusCode::kNotFound;
  return usage ? 2 : 1;
}

int RobotEnroll(const Invocation& inv) {
  auto enrolled = fleet::EnrollRobot(inv.config.dds_security, inv.robot_id, inv.enroll);
  if (!enrolled.ok()) return CertificateFailure("enroll", enrolled.status());
  const char* identity = enrolled->identity.c_str();
  std::fprintf(stderr, "enrolled %s in %s, valid until %s%s\n", identity,
               inv.config.dds_security.c_str(), enrolled->not_after.c_str(),
               enrolled->replaced ? "; its previous certificate is revoked (SIGHUP furrowd)" : "");
  std::fprintf(stderr,
               "copy to the robot: identity_ca.cert.pem permissions_ca.cert.pem governance.p7s "
               "permissions.p7s %s.cert.pem %s.key.pem\n",
               identity, identity);
  return 0;
}

int RobotRevoke(const Invocation& inv) {
  auto revoked = fleet::RevokeRobot(inv.config.dds_security, inv.robot_id);
  if (!revoked.ok()) return CertificateFailure("revoke", revoked.status());
  std::fprintf(stderr, "revoked %s (serial %s) in %s: listed in %s, grant and files removed\n",
               revoked->identity.c_str(), revoked->serial_hex.c_str(),
               inv.config.dds_security.c_str(), fleet::kIdentityCrlFile);
  std::fprintf(stderr, "it takes effect when furrowd reloads: send it SIGHUP, or restart it\n");
  return 0;
}

}  // namespace
}  // namespace furrow::server

int main(int argc, char** argv) {
  using namespace furrow::server;
  // The database, its backups and the admin token hold secrets (token hashes): owner only.
  ::umask(0077);
  auto inv = ParseInvocation(argc, argv);
  if (!inv.ok()) {
    std::fprintf(stderr, "furrowd: %s\nRun 'furrowd --help' for the options.\n",
                 inv.status().message().c_str());
    return 2;
  }
  switch (inv->command) {
    case Command::kHelp:
      std::fputs(inv->help_text.c_str(), stdout);
      return 0;
    case Command::kTokenCreate:
      return TokenCreate(*inv);
    case Command::kBackup:
      return Backup(*inv);
    case Command::kRobotEnroll:
      return RobotEnroll(*inv);
    case Command::kRobotRevoke:
      return RobotRevoke(*inv);
    case Command::kOpenApi:
      return PrintOpenApi(*inv);
    case Command::kServe:
      break;
  }
  return Serve(inv->config);
}
