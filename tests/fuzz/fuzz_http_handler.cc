// libFuzzer target: raw bytes as an HTTP/1.1 request -> furrowd's own request parsing
// (server::ParseHttpRequest: the Beast parser and translation of server/http_server.cc) ->
// api::Service::Admit on its header, then Handle on the whole request, over a real SQLite store in
// a temporary directory (one per process).
// The first byte picks how credentials go in, after the request line: none, the admin token as
// `Authorization: Bearer` (also lower-case, doubled, or a wrong token), a viewer token, an
// admin's dashboard session cookie, or a Basic header. Properties: Admit() and Handle() never
// throw or crash; Handle() answers a status between 100 and 599 that is never 500, every error
// (>= 400) is application/problem+json, and a request Admit() refuses gets the same status from
// Handle().
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "api/service.h"
#include "fuzz/fuzz_check.h"
#include "server/http_request_parse.h"
#include "storage/store.h"

namespace furrow::fuzz {
namespace {

struct Daemon {
  std::filesystem::path dir;
  std::unique_ptr<storage::Store> store;
  std::unique_ptr<api::Service> service;
  std::string admin_token, viewer_token, admin_session;
};

Daemon& TheDaemon() {
  static Daemon* daemon = [] {
    auto* d = new Daemon;
    std::string pattern = (std::filesystem::temp_directory_path() / "fuzz-http-XXXXXX").string();
    Check(mkdtemp(pattern.data()) != nullptr, "cannot create a temporary directory");
    d->dir = pattern;
    storage::StoreOptions options;
    options.path = (d->dir / "furrow.db").string();
    auto store = storage::Store::Open(options);
    Check(store.ok(), "cannot open the store: " + store.status().ToString());
    d->store = std::move(*store);
    auto admin = api::CreateToken(*d->store, storage::Role::kAdmin, "fuzz-admin");
    auto viewer = api::CreateToken(*d->store, storage::Role::kViewer, "fuzz-viewer");
    Check(admin.ok() && viewer.ok(), "cannot create the tokens");
    d->admin_token = *admin;
    d->viewer_token = *viewer;
    // A session as a sign-in stores it: the cookie's id, its hash in the store.
    d->admin_session = "fuzz-session";
    auto admin_record = d->store->FindTokenByHash(api::Sha256Hex(d->admin_token));
    Check(admin_record.ok(), "cannot read the admin token");
    storage::SessionRecord session;
    session.hash = api::Sha256Hex(d->admin_session);
    session.token_id = admin_record->id;
    session.expires_unix_ms = INT64_MAX;
    Check(d->store->InsertSession(session).ok(), "cannot store the session");
    api::ServiceOptions service;
    service.store = d->store.get();
    service.session_lifetime_s = 3600;
    d->service = api::NewService(service);
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(TheDaemon().dir, ignored);
    });
    return d;
  }();
  return *daemon;
}

std::string Credentials(std::uint8_t variant, const Daemon& d) {
  switch (variant % 8) {
    case 0:
      return "";
    case 1:
      return "Authorization: Bearer " + d.admin_token + "\r\n";
    case 2:
      return "authorization: bearer " + d.admin_token + "\r\n";
    case 3:  // joined into "Bearer a, Bearer a": not one token
      return "Authorization: Bearer " + d.admin_token + "\r\nAuthorization: Bearer " +
             d.admin_token + "\r\n";
    case 4:
      return "Authorization: Bearer fw_" + std::string(43, 'A') + "\r\n";
    case 5:
      return "Authorization: Bearer " + d.viewer_token + "\r\n";
    case 6:
      return "Cookie: a=1; furrow_session=" + d.admin_session + "\r\n";
    default:
      return "Authorization: Basic YWRtaW46YWRtaW4=\r\n";
  }
}

}  // namespace
}  // namespace furrow::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace furrow;
  using namespace furrow::fuzz;
  if (size == 0) return 0;
  Daemon& daemon = TheDaemon();
  std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (const std::size_t line_end = bytes.find("\r\n"); line_end != std::string::npos) {
    bytes.insert(line_end + 2, Credentials(data[0], daemon));
  }
  StatusOr<server::ParsedHttpRequest> parsed = server::ParseHttpRequest(bytes);
  if (!parsed.ok()) return 0;  // furrowd answers 400/413/431 itself, or waits for more bytes
  parsed->request.peer = "127.0.0.1:1";
  api::HttpRequest header_only = parsed->request;
  header_only.body.clear();
  const api::HeaderVerdict verdict = daemon.service->Admit(header_only);
  const api::HttpResponse response = daemon.service->Handle(parsed->request);
  const std::string what = parsed->request.method + " " + parsed->request.target + " -> " +
                           std::to_string(response.status);
  if (verdict.refusal) {
    Check(verdict.refusal->status == response.status, "refused at the header with " +
                                                          std::to_string(verdict.refusal->status) +
                                                          ", but the whole request gets: " + what);
  }
  Check(response.status >= 100 && response.status <= 599, "status out of range: " + what);
  Check(response.status != 500, "internal server error: " + what + " " + response.body);
  if (response.status >= 400) {
    const std::string_view type = response.Header("content-type");
    Check(type.rfind("application/problem+json", 0) == 0,
          "an error that is not problem+json: " + what + " (" + std::string(type) + ")");
  }
  daemon.service->Observe(parsed->request, response, 0.001);
  return 0;
}
