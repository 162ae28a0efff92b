// furrowd's own HTTPS (--tls-cert/--tls-key): certificates made here with the openssl command,
// spoken to with curl (and Python's ssl where curl is lenient), all as child processes; the
// transport in-process (request.tls, the end of a streamed response) and the real furrowd (start-up
// errors, plain HTTP on the port, TLS versions, SIGHUP reloads).
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "server/http_server.h"
#include "support/child_process.h"
#include "support/furrowd_process.h"
#include "support/http_client.h"
#include "support/timeout_scale.h"

#ifndef FURROW_CURL
#error "the build must define FURROW_CURL, FURROW_OPENSSL and FURROW_PYTHON (tests/CMakeLists.txt)"
#endif

namespace furrow::testing {
namespace {

struct CertificateFiles {
  std::string cert;  // PEM certificate
  std::string key;   // PEM private key, not encrypted
};

// A temporary directory, removed with everything in it at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "furrow-tls-XXXXXX").string();
    if (::mkdtemp(pattern.data()) != nullptr) path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// A self-signed certificate for 127.0.0.1 and localhost (a P-256 key), valid for a day, as
// DIR/NAME.pem and DIR/NAME.key. Each call makes a new key.
CertificateFiles MakeCertificate(const std::string& dir, const std::string& name) {
  CertificateFiles files{dir + "/" + name + ".pem", dir + "/" + name + ".key"};
  const CommandResult made = RunCommand(
      FURROW_OPENSSL,
      {"req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:P-256", "-nodes", "-days",
       "1", "-subj", "/CN=" + name, "-addext", "subjectAltName=IP:127.0.0.1,DNS:localhost",
       "-keyout", files.key, "-out", files.cert});
  EXPECT_EQ(made.exit_code, 0) << made.stderr_text;
  return files;
}

// Copies `from` over `to` by a rename, as certificate tools replace files.
void Replace(const std::string& from, const std::string& to) {
  std::filesystem::copy_file(from, to + ".new", std::filesystem::copy_options::overwrite_existing);
  std::filesystem::rename(to + ".new", to);
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::trunc) << text;
}

// curl without a config file or proxy, failing on HTTP errors; stdout is the body.
CommandResult Curl(const std::vector<std::string>& args) {
  std::vector<std::string> all = {"-q", "-sS", "--fail", "--noproxy", "*", "--max-time"};
  all.push_back(std::to_string(static_cast<int>(ScaledTimeout(10))));
  all.insert(all.end(), args.begin(), args.end());
  return RunCommand(FURROW_CURL, all);
}

std::string HttpsUrl(uint16_t port, const std::string& path) {
  return "https://127.0.0.1:" + std::to_string(port) + path;
}

constexpr int kCurlSslConnectError = 35;
constexpr int kCurlPeerFailedVerification = 60;

std::string LargeBody() {
  std::string body;
  for (int i = 0; body.size() < 100 * 1024; ++i) body += std::to_string(i) + "\n";
  return body;
}

// The transport in-process: /tls answers whether the request came over TLS, /stream streams
// three events and ends, /large is 100 KB (many TLS records; /tls fits in one with its header).
class TlsHandler : public api::HttpHandler {
 public:
  api::HttpResponse Handle(const api::HttpRequest& request) override {
    api::HttpResponse response;
    response.SetHeader("Content-Type", "text/plain");
    if (request.target == "/tls") response.body = request.tls ? "tls" : "plain";
    if (request.target == "/large") response.body = LargeBody();
    if (request.target == "/stream") {
      response.SetHeader("Content-Type", "text/event-stream");
      response.start_stream = [](std::shared_ptr<api::ResponseStream> stream) {
        for (int i = 0; i < 3; ++i) stream->Write("data: " + std::to_string(i) + "\n\n");
        stream->Close();
      };
    }
    return response;
  }
};

class TlsTransportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(dir_.path().empty());
    certificate_ = MakeCertificate(dir_.path(), "server");
  }
  std::unique_ptr<server::HttpServer> StartServer(bool tls) {
    server::HttpServerOptions options;
    if (tls) {
      options.tls_cert_file = certificate_.cert;
      options.tls_key_file = certificate_.key;
    }
    auto started = server::HttpServer::Start(options, &handler_);
    EXPECT_TRUE(started.ok()) << started.status().ToString();
    return started.ok() ? std::move(*started) : nullptr;
  }

  TempDir dir_;
  CertificateFiles certificate_;
  TlsHandler handler_;
};

TEST_F(TlsTransportTest, RequestsSayWhetherTheyCameOverTls) {
  auto https = StartServer(true);
  ASSERT_NE(https, nullptr);
  const CommandResult over_tls =
      Curl({"--cacert", certificate_.cert, HttpsUrl(https->port(), "/tls")});
  EXPECT_EQ(over_tls.exit_code, 0) << over_tls.stderr_text;
  EXPECT_EQ(over_tls.stdout_text, "tls");

  const CommandResult large =
      Curl({"--cacert", certificate_.cert, HttpsUrl(https->port(), "/large")});
  EXPECT_EQ(large.exit_code, 0) << large.stderr_text;
  EXPECT_TRUE(large.stdout_text == LargeBody()) << large.stdout_text.size() << " bytes";

  auto http = StartServer(false);
  ASSERT_NE(http, nullptr);
  HttpClient client(http->port());
  auto plain = client.Get("/tls");
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  EXPECT_EQ(plain->body, "plain");
}

// A TLS client (Python's ssl) that sends `GET PATH` with `Connection: close` and prints what it
// reads until the end; it fails with SSLEOFError when the server closes without close_notify
// (so the client cannot tell the end of the body from a cut).
constexpr char kStrictTlsClient[] = R"(
import socket, ssl, sys
port, ca_file, path = int(sys.argv[1]), sys.argv[2], sys.argv[3]
context = ssl.create_default_context(cafile=ca_file)
with socket.create_connection(("127.0.0.1", port), timeout=10) as raw:
    with context.wrap_socket(raw, server_hostname="127.0.0.1", suppress_ragged_eofs=False) as tls:
        request = "GET %s HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n" % path
        tls.sendall(request.encode())
        received = b""
        while True:
            chunk = tls.recv(65536)
            if not chunk:
                break
            received += chunk
sys.stdout.write(received.decode())
)";

// The body of a streamed response ends with the connection, and a kept-alive connection that
// closes after its response ends too: both with close_notify.
TEST_F(TlsTransportTest, ConnectionsEndWithCloseNotify) {
  auto https = StartServer(true);
  ASSERT_NE(https, nullptr);
  for (const std::string path : {"/stream", "/tls"}) {
    const CommandResult read = RunCommand(
        FURROW_PYTHON,
        {"-c", kStrictTlsClient, std::to_string(https->port()), certificate_.cert, path});
    EXPECT_EQ(read.exit_code, 0) << path << ": " << read.stderr_text;
    const std::size_t header_end = read.stdout_text.find("\r\n\r\n");
    ASSERT_NE(header_end, std::string::npos) << path << ": " << read.stdout_text;
    const std::string body = read.stdout_text.substr(header_end + 4);
    EXPECT_EQ(body, path == "/stream" ? "data: 0\n\ndata: 1\n\ndata: 2\n\n" : "tls") << path;
  }
}

TEST_F(TlsTransportTest, StartFailsWithoutItsKey) {
  server::HttpServerOptions options;
  options.tls_cert_file = certificate_.cert;
  auto started = server::HttpServer::Start(options, &handler_);
  ASSERT_FALSE(started.ok());
  EXPECT_EQ(started.status().code(), StatusCode::kInvalidArgument);
}

class FurrowdTlsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(dir_.path().empty());
    // furrowd reads these two paths; the tests replace their contents.
    served_ = {dir_.path() + "/served.pem", dir_.path() + "/served.key"};
    first_ = MakeCertificate(dir_.path(), "first");
    Replace(first_.cert, served_.cert);
    Replace(first_.key, served_.key);
    FurrowdOptions options;
    options.args = {"--tls-cert", served_.cert, "--tls-key", served_.key};
    auto started = FurrowdProcess::Start(options);
    ASSERT_TRUE(started.ok()) << started.status().ToString();
    daemon_ = std::move(*started);
  }

  CommandResult Healthz(const std::string& ca_file) {
    return Curl({"--cacert", ca_file, HttpsUrl(daemon_->port(), "/healthz")});
  }

  // Sends SIGHUP and waits for furrowd's log line about it.
  void Reload(const std::string& expected_event, size_t count = 1) {
    ASSERT_EQ(::kill(daemon_->pid(), SIGHUP), 0);
    ASSERT_TRUE(daemon_->WaitForLogEvent(expected_event, ScaledTimeout(10), count))
        << daemon_->StderrText();
  }

  TempDir dir_;
  CertificateFiles served_;
  CertificateFiles first_;
  std::unique_ptr<FurrowdProcess> daemon_;
};

TEST_F(FurrowdTlsTest, ServesHttpsOnLoopbackToAClientTrustingItsCertificate) {
  const CommandResult healthz = Healthz(first_.cert);
  EXPECT_EQ(healthz.exit_code, 0) << healthz.stderr_text;
  EXPECT_NE(healthz.stdout_text.find("ok"), std::string::npos) << healthz.stdout_text;
  const auto listening = daemon_->LogEvents("listening");
  ASSERT_FALSE(listening.empty());
  EXPECT_EQ(listening.back().value("tls", false), true);
  EXPECT_EQ(listening.back().value("address", "").rfind("127.0.0.1:", 0), 0u);
}

// Heavy requests run on the worker pool while the connection is watched for the client going
// away: over TLS the watch and the answer share the encrypted stream, and both must hold.
TEST_F(FurrowdTlsTest, PlansAndReadsAMissionOverHttps) {
  const std::vector<std::string> common = {
      "--cacert", first_.cert,
      "-H",       "Authorization: Bearer " + daemon_->admin_token(),
      "-H",       "Content-Type: application/json"};
  auto post = [&](const std::string& path, const std::string& body) {
    std::vector<std::string> args = common;
    args.insert(args.end(), {"-d", body, HttpsUrl(daemon_->port(), path)});
    return Curl(args);
  };
  const CommandResult field =
      post("/v1/fields", R"({"name":"plot","boundary":[[0,0],[6,0],[6,3],[0,3]]})");
  ASSERT_EQ(field.exit_code, 0) << field.stderr_text;
  const CommandResult mission = post("/v1/missions", R"({"field_id":1,"order":"paper"})");
  ASSERT_EQ(mission.exit_code, 0) << mission.stderr_text;
  EXPECT_NE(mission.stdout_text.find("\"segments\""), std::string::npos) << mission.stdout_text;
  std::vector<std::string> get = common;
  get.push_back(HttpsUrl(daemon_->port(), "/v1/missions/1"));
  const CommandResult read = Curl(get);
  ASSERT_EQ(read.exit_code, 0) << read.stderr_text;
  EXPECT_EQ(read.stdout_text, mission.stdout_text);
}

TEST_F(FurrowdTlsTest, AClientThatDoesNotTrustTheCertificateFailsVerification) {
  const CommandResult untrusted = Curl({HttpsUrl(daemon_->port(), "/healthz")});
  EXPECT_EQ(untrusted.exit_code, kCurlPeerFailedVerification) << untrusted.stderr_text;
  EXPECT_EQ(untrusted.stdout_text, "");
}

TEST_F(FurrowdTlsTest, PlainHttpGetsNoHttpAnswerAndFurrowdKeepsServing) {
  HttpClient client(daemon_->port());
  ASSERT_TRUE(client.Connect().ok());
  ASSERT_TRUE(client.SendRaw("GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n").ok());
  const std::string reply = client.ReadUntilClose(ScaledTimeout(5));
  EXPECT_EQ(reply.find("HTTP/"), std::string::npos) << reply;
  EXPECT_EQ(reply.find("healthz"), std::string::npos) << reply;
  EXPECT_TRUE(daemon_->running());
  const CommandResult healthz = Healthz(first_.cert);
  EXPECT_EQ(healthz.exit_code, 0) << healthz.stderr_text;
}

// The client allows old versions (SECLEVEL=0, which OpenSSL 3 needs for TLS 1.0/1.1), so that
// the refusal is the server's.
TEST_F(FurrowdTlsTest, OnlyTls12AndLaterAreSpoken) {
  const std::string url = HttpsUrl(daemon_->port(), "/healthz");
  const std::vector<std::string> permissive = {"--cacert", first_.cert, "--ciphers",
                                               "DEFAULT:@SECLEVEL=0"};
  auto with = [&](std::vector<std::string> versions) {
    versions.insert(versions.begin(), permissive.begin(), permissive.end());
    versions.push_back(url);
    return Curl(versions);
  };
  EXPECT_EQ(with({"--tlsv1.0", "--tls-max", "1.1"}).exit_code, kCurlSslConnectError);
  EXPECT_EQ(with({"--tlsv1.0", "--tls-max", "1.0"}).exit_code, kCurlSslConnectError);
  const CommandResult tls12 = with({"--tlsv1.2", "--tls-max", "1.2"});
  EXPECT_EQ(tls12.exit_code, 0) << tls12.stderr_text;
  const CommandResult tls13 = with({"--tlsv1.3"});
  EXPECT_EQ(tls13.exit_code, 0) << tls13.stderr_text;
}

TEST_F(FurrowdTlsTest, SighupServesTheNewCertificateToNewConnections) {
  const CertificateFiles second = MakeCertificate(dir_.path(), "second");
  Replace(second.cert, served_.cert);
  Replace(second.key, served_.key);
  Reload("tls_reloaded");
  const CommandResult trusting_second = Healthz(second.cert);
  EXPECT_EQ(trusting_second.exit_code, 0) << trusting_second.stderr_text;
  EXPECT_EQ(Healthz(first_.cert).exit_code, kCurlPeerFailedVerification);
}

TEST_F(FurrowdTlsTest, AFailedReloadKeepsTheOldCertificate) {
  WriteFile(served_.key, "-----BEGIN PRIVATE KEY-----\nnot a key\n-----END PRIVATE KEY-----\n");
  Reload("tls_reload_failed");
  // A key that parses but belongs to another certificate fails too.
  const CertificateFiles other = MakeCertificate(dir_.path(), "other");
  Replace(other.key, served_.key);
  Reload("tls_reload_failed", 2);
  const auto failures = daemon_->LogEvents("tls_reload_failed");
  ASSERT_EQ(failures.size(), 2u);
  EXPECT_NE(failures[0].value("error", "").find(served_.key), std::string::npos) << failures[0];
  EXPECT_NE(failures[1].value("error", "").find("does not match"), std::string::npos)
      << failures[1];
  EXPECT_TRUE(daemon_->running());
  const CommandResult healthz = Healthz(first_.cert);
  EXPECT_EQ(healthz.exit_code, 0) << healthz.stderr_text;
}

TEST(FurrowdTlsConfigTest, BadCertificateSettingsStopTheStartWithExitCode2) {
  TempDir dir;
  ASSERT_FALSE(dir.path().empty());
  const CertificateFiles mine = MakeCertificate(dir.path(), "mine");
  const CertificateFiles other = MakeCertificate(dir.path(), "other");
  const std::string garbage = dir.path() + "/garbage.pem";
  WriteFile(garbage, "not a certificate\n");
  const std::string encrypted_key = dir.path() + "/encrypted.key";
  const CommandResult encrypted = RunCommand(
      FURROW_OPENSSL,
      {"pkey", "-in", mine.key, "-aes256", "-passout", "pass:secret", "-out", encrypted_key});
  ASSERT_EQ(encrypted.exit_code, 0) << encrypted.stderr_text;
  const std::string data_dir = dir.path() + "/data";
  struct Case {
    std::vector<std::string> args;
    std::string message;  // a part of the error on stderr
  };
  const std::vector<Case> cases = {
      {{"--tls-cert", mine.cert}, "--tls-cert and --tls-key go together"},
      {{"--tls-key", mine.key}, "--tls-cert and --tls-key go together"},
      {{"--tls-cert", garbage, "--tls-key", mine.key},
       "cannot load the TLS certificate " + garbage},
      {{"--tls-cert", mine.cert, "--tls-key", garbage},
       "cannot load the TLS private key " + garbage},
      {{"--tls-cert", mine.cert, "--tls-key", other.key}, "does not match the certificate"},
      // Refused without asking for the passphrase (a prompt would wait for the timeout).
      {{"--tls-cert", mine.cert, "--tls-key", encrypted_key},
       "cannot load the TLS private key " + encrypted_key},
      {{"--tls-cert", dir.path() + "/missing.pem", "--tls-key", mine.key}, "missing.pem"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"--listen", "127.0.0.1:0", "--data-dir", data_dir};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const CommandResult run = RunFurrowd(args);
    EXPECT_EQ(run.exit_code, 2) << c.message << "\n" << run.stderr_text;
    EXPECT_NE(run.stderr_text.find(c.message), std::string::npos) << run.stderr_text;
  }
  EXPECT_FALSE(std::filesystem::exists(data_dir)) << "a refused start touches nothing";
}

TEST(FurrowdPlainSighupTest, SighupWithoutTlsChangesNothing) {
  auto daemon = FurrowdProcess::Start();
  ASSERT_TRUE(daemon.ok()) << daemon.status().ToString();
  ASSERT_EQ(::kill((*daemon)->pid(), SIGHUP), 0);
  ASSERT_TRUE((*daemon)->WaitForLogEvent("reload_skipped", ScaledTimeout(10)));
  auto healthz = (*daemon)->Client().Get("/healthz");
  ASSERT_TRUE(healthz.ok()) << healthz.status().ToString();
  EXPECT_EQ(healthz->status, 200);
}

}  // namespace
}  // namespace furrow::testing
