#include "server/config.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <vector>

#ifndef FURROW_WEB_DIR
#error "the build must define FURROW_WEB_DIR (server/CMakeLists.txt)"
#endif

namespace furrow::server {
namespace {

// Options that an environment variable can set. CLI11 lets a config file win over the
// environment, so the environment is applied here instead, as if it were given as flags that
// the command line overrides.
struct EnvOption {
  const char* flag;
  const char* env;
};
constexpr EnvOption kEnvOptions[] = {
    {"--config", "FURROW_CONFIG"},
    {"--listen", "FURROW_LISTEN"},
    {"--tls-cert", "FURROW_TLS_CERT"},
    {"--tls-key", "FURROW_TLS_KEY"},
    {"--data-dir", "FURROW_DATA_DIR"},
    {"--threads", "FURROW_THREADS"},
    {"--max-body-bytes", "FURROW_MAX_BODY_BYTES"},
    {"--max-header-bytes", "FURROW_MAX_HEADER_BYTES"},
    {"--header-timeout-s", "FURROW_HEADER_TIMEOUT_S"},
    {"--idle-timeout-s", "FURROW_IDLE_TIMEOUT_S"},
    {"--body-timeout-s", "FURROW_BODY_TIMEOUT_S"},
    {"--drain-timeout-s", "FURROW_DRAIN_TIMEOUT_S"},
    {"--max-connections", "FURROW_MAX_CONNECTIONS"},
    {"--max-connections-per-address", "FURROW_MAX_CONNECTIONS_PER_ADDRESS"},
    {"--max-connections-per-token", "FURROW_MAX_CONNECTIONS_PER_TOKEN"},
    {"--unauthenticated-idle-timeout-s", "FURROW_UNAUTHENTICATED_IDLE_TIMEOUT_S"},
    {"--unauthenticated-max-body-bytes", "FURROW_UNAUTHENTICATED_MAX_BODY_BYTES"},
    {"--max-streams-per-token", "FURROW_MAX_STREAMS_PER_TOKEN"},
    {"--max-streams-per-address", "FURROW_MAX_STREAMS_PER_ADDRESS"},
    {"--worker-threads", "FURROW_WORKER_THREADS"},
    {"--heavy-queue", "FURROW_HEAVY_QUEUE"},
    {"--heavy-per-token", "FURROW_HEAVY_PER_TOKEN"},
    {"--sync", "FURROW_SYNC"},
    {"--log-level", "FURROW_LOG_LEVEL"},
    {"--dds-profile", "FURROW_DDS_PROFILE"},
    {"--dds-security", "FURROW_DDS_SECURITY"},
    {"--domain", "FURROW_DOMAIN"},
    {"--robot-lease-s", "FURROW_ROBOT_LEASE_S"},
    {"--dispatch-resend-s", "FURROW_DISPATCH_RESEND_S"},
    {"--robot-lost-grace-s", "FURROW_ROBOT_LOST_GRACE_S"},
    {"--resume-overlap-m", "FURROW_RESUME_OVERLAP_M"},
    {"--web-dir", "FURROW_WEB_DIR"},
    {"--session-lifetime-s", "FURROW_SESSION_LIFETIME_S"},
};

}  // namespace

std::vector<std::string> ConfigFileKeys() {
  std::vector<std::string> keys;
  for (const EnvOption& option : kEnvOptions) {
    if (std::string(option.flag) != "--config") keys.push_back(std::string(option.flag).substr(2));
  }
  return keys;
}

namespace {

std::string EnvNameOf(const std::string& flag) {
  for (const EnvOption& option : kEnvOptions) {
    if (flag == option.flag) return option.env;
  }
  return "";
}

bool OnCommandLine(const std::vector<std::string>& args, const std::string& flag) {
  return std::any_of(args.begin(), args.end(), [&](const std::string& arg) {
    return arg == flag || arg.rfind(flag + "=", 0) == 0;
  });
}

// Adds a server option with its environment variable named in the help text.
template <typename T>
CLI::Option* AddOption(CLI::App& app, const std::string& flag, const std::string& type, T& value,
                       const std::string& description) {
  return app.add_option(flag, value, description + " [env " + EnvNameOf(flag) + "]")
      ->type_name(type)
      ->capture_default_str();
}

constexpr char kFooter[] = R"(
Every option can also be set by its environment variable or, without the leading dashes, as a
key of the config file (TOML or INI, e.g. `listen = "0.0.0.0:8080"`). Precedence:
flag > environment > config file > default.

Subcommands:
  furrowd token create --role viewer|operator|admin [--name N] [--db PATH | --data-dir DIR]
      create an API token and print it once on stdout
  furrowd backup --to PATH [--data-dir DIR]
      write a consistent copy of the database while furrowd runs or not
  furrowd robot enroll ROBOT_ID [--days N] [--force] --dds-security DIR
      issue the robot's certificate and grant from the folder's CAs (other robots unchanged)
  furrowd robot revoke ROBOT_ID --dds-security DIR
      put the robot's certificate on the folder's revocation list, remove its grant and files;
      takes effect when furrowd reloads (SIGHUP) or restarts

On first start with no tokens, furrowd writes an admin token to DATA_DIR/admin.token (mode 0600)
and prints the dashboard's sign-in link, http://HOST:PORT/login?token=..., once on stdout (never
in the log). The dashboard is at http://HOST:PORT/ (sign in with any token at /login).
With --tls-cert and --tls-key the same is served as https://HOST:PORT/.
Logs are JSON lines on stderr. SIGTERM or SIGINT stops gracefully: requests in flight finish.
SIGHUP reloads: the TLS certificate and key (a failed reload keeps the old ones) and, with
--dds-security, the fleet link's participant, made again from the folder (a robot revoked since
can no longer authenticate; the others rejoin).
Exit codes: 0 success, 1 runtime failure, 2 bad configuration or usage.)";

}  // namespace

std::string DefaultWebDir() {
  return FURROW_WEB_DIR;
}

StatusOr<std::pair<std::string, uint16_t>> ParseListen(const std::string& listen) {
  const size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == listen.size()) {
    return Status::InvalidArgument("listen address '" + listen + "' is not HOST:PORT");
  }
  std::string host = listen.substr(0, colon);
  if (host.front() == '[') {
    if (host.back() != ']' || host.size() < 3) {
      return Status::InvalidArgument("listen address '" + listen + "' has a bad [IPv6] host");
    }
    host = host.substr(1, host.size() - 2);
  } else if (host.find(':') != std::string::npos) {
    return Status::InvalidArgument("listen address '" + listen +
                                   "': write an IPv6 host in brackets, [::1]:8080");
  }
  const std::string port_text = listen.substr(colon + 1);
  unsigned port = 0;
  const auto [end, ec] =
      std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (ec != std::errc() || end != port_text.data() + port_text.size() || port > 65535) {
    return Status::InvalidArgument("listen address '" + listen + "': port '" + port_text +
                                   "' is not a number in 0..65535");
  }
  return std::make_pair(host, static_cast<uint16_t>(port));
}

HttpServerOptions ServerConfig::ServerOptions() const {
  HttpServerOptions options;
  auto host_port = ParseListen(listen);
  if (host_port.ok()) std::tie(options.host, options.port) = *host_port;
  options.threads = threads;
  options.max_body_bytes = static_cast<size_t>(max_body_bytes);
  options.max_header_bytes = static_cast<size_t>(max_header_bytes);
  options.header_timeout_s = header_timeout_s;
  options.idle_timeout_s = idle_timeout_s;
  options.body_timeout_s = body_timeout_s;
  options.drain_timeout_s = drain_timeout_s;
  options.max_connections = max_connections;
  options.max_connections_per_address = max_connections_per_address;
  options.max_connections_per_token = max_connections_per_token;
  options.unauthenticated_idle_timeout_s = unauthenticated_idle_timeout_s;
  options.unauthenticated_max_body_bytes = static_cast<size_t>(unauthenticated_max_body_bytes);
  options.tls_cert_file = tls_cert;
  options.tls_key_file = tls_key;
  return options;
}

WorkerPoolOptions ServerConfig::WorkerOptions() const {
  WorkerPoolOptions options;
  options.threads = worker_threads;
  options.max_queued = heavy_queue;
  options.max_per_caller = heavy_per_token;
  return options;
}

LogLevel ServerConfig::Level() const {
  return ParseLogLevel(log_level).value_or(LogLevel::kInfo);
}

StatusOr<Invocation> ParseInvocation(int argc, const char* const* argv, const EnvLookup& env) {
  Invocation inv;
  ServerConfig& c = inv.config;

  CLI::App app("furrowd: Furrow's REST/JSON daemon (fields, missions, telemetry, tokens).",
               "furrowd");
  app.footer(kFooter);
  app.set_config("--config", "", "read options from this TOML/INI file [env FURROW_CONFIG]")
      ->type_name("FILE");
  app.allow_config_extras(CLI::config_extras_mode::error);
  AddOption(app, "--listen", "HOST:PORT", c.listen,
            "address to listen on, HOST:PORT (port 0: ephemeral)")
      ->check([](const std::string& value) {
        auto parsed = ParseListen(value);
        return parsed.ok() ? std::string() : parsed.status().message();
      });
  AddOption(app, "--tls-cert", "FILE", c.tls_cert,
            "serve HTTPS (TLS 1.2+) with this PEM certificate chain, leaf first; needs --tls-key; "
            "SIGHUP reloads both; default plain HTTP")
      ->check(CLI::ExistingFile);
  AddOption(app, "--tls-key", "FILE", c.tls_key,
            "the PEM private key of --tls-cert (not encrypted)")
      ->check(CLI::ExistingFile);
  AddOption(app, "--data-dir", "DIR", c.data_dir,
            "directory of furrow.db and admin.token (made 0700)")
      ->check([](const std::string& value) {
        return value.empty() ? std::string("the data dir must not be empty") : std::string();
      });
  AddOption(app, "--threads", "N", c.threads,
            "I/O threads (accept, read, write, handle light requests)")
      ->check(CLI::Range(1, 1024));
  AddOption(app, "--max-body-bytes", "BYTES", c.max_body_bytes, "largest request body (413 beyond)")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 30));
  AddOption(app, "--max-header-bytes", "BYTES", c.max_header_bytes,
            "largest request line plus header (431 beyond)")
      ->check(CLI::Range(int64_t{1024}, int64_t{1} << 20));
  AddOption(app, "--header-timeout-s", "SECONDS", c.header_timeout_s,
            "seconds for a whole request header to arrive")
      ->check(CLI::PositiveNumber);
  AddOption(app, "--idle-timeout-s", "SECONDS", c.idle_timeout_s,
            "seconds a kept-alive connection may stay silent")
      ->check(CLI::PositiveNumber);
  AddOption(app, "--body-timeout-s", "SECONDS", c.body_timeout_s,
            "seconds to receive a request body, and to send a response")
      ->check(CLI::PositiveNumber);
  AddOption(app, "--drain-timeout-s", "SECONDS", c.drain_timeout_s,
            "seconds requests in flight get to finish on shutdown")
      ->check(CLI::PositiveNumber);
  AddOption(app, "--max-connections", "N", c.max_connections,
            "connections served at once (idle ones count); beyond, 503 and close")
      ->check(CLI::Range(1, 1000000));
  AddOption(app, "--max-connections-per-address", "N", c.max_connections_per_address,
            "connections served at once from one client address; beyond, 429 and close (behind "
            "a reverse proxy, raise it to --max-connections)")
      ->check(CLI::Range(1, 1000000));
  AddOption(app, "--max-connections-per-token", "N", c.max_connections_per_token,
            "connections one token (with its browser sessions) may hold at once, counted from "
            "its first request on each; beyond, 429 and close")
      ->check(CLI::Range(1, 1000000));
  AddOption(app, "--unauthenticated-idle-timeout-s", "SECONDS", c.unauthenticated_idle_timeout_s,
            "seconds a kept-alive connection may stay silent while none of its requests carried "
            "a valid token (at most --idle-timeout-s)")
      ->check(CLI::PositiveNumber);
  AddOption(app, "--unauthenticated-max-body-bytes", "BYTES", c.unauthenticated_max_body_bytes,
            "largest body of a request without a valid token (the login form); 413 beyond")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 30));
  AddOption(app, "--max-streams-per-token", "N", c.max_streams_per_token,
            "event streams one token may hold open; beyond, 429")
      ->check(CLI::Range(1, 1000000));
  AddOption(app, "--max-streams-per-address", "N", c.max_streams_per_address,
            "event streams one client address may hold open; beyond, 429")
      ->check(CLI::Range(1, 1000000));
  AddOption(app, "--worker-threads", "N", c.worker_threads,
            "threads for heavy requests (planning, reports, mission renders), apart from the "
            "--threads that read and answer the others")
      ->check(CLI::Range(1, 1024));
  AddOption(app, "--heavy-queue", "N", c.heavy_queue,
            "heavy requests that may wait for a worker thread; beyond, 503 with Retry-After")
      ->check(CLI::Range(0, 100000));
  AddOption(app, "--heavy-per-token", "N", c.heavy_per_token,
            "heavy requests one token may have waiting or running; beyond, 429 with Retry-After")
      ->check(CLI::Range(1, 100000));
  AddOption(app, "--sync", "MODE", c.sync,
            "SQLite synchronous mode: normal (a power cut may lose the last commits) or full")
      ->check(CLI::IsMember({"normal", "full"}));
  AddOption(app, "--log-level", "LEVEL", c.log_level, "least severe log level written")
      ->check(CLI::IsMember({"debug", "info", "warn", "error"}));
  AddOption(app, "--dds-profile", "loopback|FILE.xml", c.dds_profile,
            "fleet link transport: loopback (nothing leaves the machine) or a Fast DDS XML "
            "profiles file")
      ->check([](const std::string& value) {
        std::string path = value;
        return value == "loopback" ? std::string() : CLI::ExistingFile(path);
      });
  AddOption(app, "--dds-security", "DIR", c.dds_security,
            "DDS Security for the fleet link: the folder of deploy/dds-security/make-certs.sh "
            "(authenticate as furrowd, encrypt, enforce the signed permissions); default off")
      ->check(CLI::ExistingDirectory);
  AddOption(app, "--domain", "N", c.domain, "DDS domain id of the fleet link")
      ->check(CLI::Range(0, 232));
  AddOption(app, "--robot-lease-s", "SECONDS", c.robot_lease_s,
            "a robot silent this long is offline (agents must offer --liveliness-lease-s at "
            "most this)")
      ->check(CLI::PositiveNumber);
  AddOption(app, "--dispatch-resend-s", "SECONDS", c.dispatch_resend_s,
            "re-send an unacknowledged mission or command this often")
      ->check(CLI::PositiveNumber);
  AddOption(app, "--robot-lost-grace-s", "SECONDS", c.robot_lost_grace_s,
            "an offline robot keeps its active run this long (link_lost event), then the run "
            "is aborted; 0 aborts at once")
      ->check(CLI::NonNegativeNumber);
  AddOption(app, "--resume-overlap-m", "METRES", c.resume_overlap_m,
            "POST /v1/missions/{id}/resume of an aborted or cancelled run starts the new run this "
            "far before the last confirmed position, so that no strip is left unseeded")
      ->check(CLI::Range(0.0, 1000.0))
      ->check([](const std::string& value) {
        // CLI::Range lets NaN through (every comparison with it is false).
        return std::isfinite(std::strtod(value.c_str(), nullptr)) ? std::string()
                                                                  : std::string("not finite");
      });
  AddOption(app, "--web-dir", "DIR", c.web_dir,
            "the dashboard's files (index.html, login.html, assets) served at /")
      ->check([](const std::string& value) {
        return value.empty() ? std::string("the web dir must not be empty") : std::string();
      });
  AddOption(app, "--session-lifetime-s", "SECONDS", c.session_lifetime_s,
            "a dashboard sign-in lasts this long from /login, then the browser signs in again")
      ->check(CLI::Range(int64_t{60}, int64_t{366} * 24 * 3600));

  CLI::App* token = app.add_subcommand("token", "manage API tokens");
  token->footer("");  // subcommands would inherit the long footer
  token->require_subcommand(1);
  token->fallthrough();
  CLI::App* create = token->add_subcommand("create", "create a token and print it once on stdout");
  create->footer("");
  create->fallthrough();
  create->add_option("--role", inv.token_role, "the token's role")
      ->required()
      ->check(CLI::IsMember({"viewer", "operator", "admin"}));
  create->add_option("--name", inv.token_name, "a label for the token")->capture_default_str();
  create->add_option("--db", inv.token_db, "the database file (default: DATA_DIR/furrow.db)");

  CLI::App* backup = app.add_subcommand("backup", "copy the database consistently (online)");
  backup->footer("");
  backup->fallthrough();
  backup->add_option("--to", inv.backup_to, "the copy's path")->required();

  CLI::App* robot = app.add_subcommand(
      "robot", "enroll or revoke a robot's DDS Security certificate in the --dds-security folder");
  robot->footer("");
  robot->require_subcommand(1);
  robot->fallthrough();
  CLI::App* enroll = robot->add_subcommand(
      "enroll", "issue the robot's key, certificate and grant with the folder's CA keys");
  enroll->footer("");
  enroll->fallthrough();
  enroll->add_option("ROBOT_ID", inv.robot_id, "the robot id (letters, digits, '-', '_', '.')")
      ->required();
  enroll->add_option("--days", inv.enroll.days, "validity of the certificate and of the grant")
      ->capture_default_str()
      ->check(CLI::Range(1, fleet::kMaxEnrollDays));
  enroll->add_flag("--force", inv.enroll.force,
                   "replace an enrolled robot's certificate (the old one is revoked)");
  CLI::App* revoke = robot->add_subcommand(
      "revoke", "revoke the robot's certificate (effective when furrowd reloads: SIGHUP)");
  revoke->footer("");
  revoke->fallthrough();
  revoke->add_option("ROBOT_ID", inv.robot_id, "the robot id")->required();
  CLI::App* openapi = app.add_subcommand(
      "openapi", "print the OpenAPI document served at /v1/openapi.json on stdout and exit");
  openapi->footer("");
  openapi->fallthrough();
  app.require_subcommand(0, 1);

  std::vector<std::string> args(argv + std::min(argc, 1), argv + argc);
  std::vector<std::string> from_env;
  std::vector<std::string> injected;
  for (const EnvOption& option : kEnvOptions) {
    const char* value = env(option.env);
    if (value == nullptr || *value == '\0' || OnCommandLine(args, option.flag)) continue;
    injected.push_back(std::string(option.flag) + "=" + value);
    from_env.push_back(option.env);
  }
  args.insert(args.begin(), injected.begin(), injected.end());
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments last first

  try {
    app.parse(args);
  } catch (const CLI::CallForHelp&) {
    inv.command = Command::kHelp;
    inv.help_text = app.help();
    return inv;
  } catch (const CLI::ParseError& e) {
    std::string message = e.what();
    if (!from_env.empty()) {
      message += " (environment applied:";
      for (const std::string& name : from_env) message += " " + name;
      message += ")";
    }
    return Status::InvalidArgument(message);
  }
  if (auto* config = app.get_config_ptr(); config != nullptr && config->count() > 0) {
    c.config_file = config->as<std::string>();
  }
  if (create->parsed()) {
    inv.command = Command::kTokenCreate;
    if (inv.token_name.empty()) return Status::InvalidArgument("--name must not be empty");
  } else if (backup->parsed()) {
    inv.command = Command::kBackup;
  } else if (openapi->parsed()) {
    inv.command = Command::kOpenApi;
  } else if (enroll->parsed() || revoke->parsed()) {
    inv.command = enroll->parsed() ? Command::kRobotEnroll : Command::kRobotRevoke;
    if (c.dds_security.empty()) {
      return Status::InvalidArgument("robot " +
                                     std::string(enroll->parsed() ? "enroll" : "revoke") +
                                     " needs the security folder: --dds-security DIR (or "
                                     "FURROW_DDS_SECURITY, or dds-security in the config file)");
    }
  }
  if (c.tls_cert.empty() != c.tls_key.empty()) {
    return Status::InvalidArgument(
        "--tls-cert and --tls-key go together: give both for HTTPS, or neither for plain HTTP");
  }
  if (inv.command == Command::kServe && !c.tls_cert.empty()) {
    if (Status status = CheckTlsFiles(c.tls_cert, c.tls_key); !status.ok()) {
      return Status::InvalidArgument("--tls-cert/--tls-key: " + status.message());
    }
  }
  return inv;
}

}  // namespace furrow::server
