// The dashboard's routes: the page at / (for a request with a valid credential, else a redirect
// to the login), the login form and its POST (which start a session and set its cookie), the
// sign-out, and the static assets under ServiceOptions::web_dir. The assets are open: they hold
// no data; the API calls the page makes are authorised like any other.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "routes.h"

namespace furrow::api {
namespace {

namespace fs = std::filesystem;

// Content types by file extension; others are served as application/octet-stream.
constexpr std::pair<std::string_view, std::string_view> kMediaTypes[] = {
    {".html", "text/html; charset=utf-8"},
    {".js", "text/javascript; charset=utf-8"},
    {".mjs", "text/javascript; charset=utf-8"},
    {".css", "text/css; charset=utf-8"},
    {".json", "application/json"},
    {".map", "application/json"},
    {".svg", "image/svg+xml"},
    {".png", "image/png"},
    {".ico", "image/x-icon"},
    {".woff2", "font/woff2"},
    {".txt", "text/plain; charset=utf-8"},
    {".md", "text/markdown; charset=utf-8"}};

// Pages may load only this origin's scripts, styles and data (farms are offline: no CDN).
// Inline styles stay allowed: the chart library and the SVG map set style attributes.
constexpr char kPagePolicy[] =
    "default-src 'self'; img-src 'self' data:; style-src 'self' 'unsafe-inline'; "
    "object-src 'none'; base-uri 'none'; form-action 'self'; frame-ancestors 'none'";

// Vendored libraries never change under the same path without a furrowd upgrade.
constexpr char kVendorCache[] = "public, max-age=31536000, immutable";

std::string_view MediaTypeOf(const std::string& path) {
  const std::size_t dot = path.rfind('.');
  if (dot != std::string::npos) {
    const std::string_view extension = std::string_view(path).substr(dot);
    for (const auto& [known, type] : kMediaTypes) {
      if (extension == known) return type;
    }
  }
  return "application/octet-stream";
}

// What the asset route may answer, for the OpenAPI document: each type of kMediaTypes once,
// without its parameters, and the fallback.
std::vector<ResponseMedia> AssetMedia() {
  std::vector<ResponseMedia> media;
  auto add = [&](std::string_view type) {
    const std::string bare(type.substr(0, type.find(';')));
    for (const ResponseMedia& known : media) {
      if (known.media_type == bare) return;
    }
    media.push_back({bare, "", "a file under the web dir"});
  };
  for (const auto& entry : kMediaTypes) add(entry.second);
  add(MediaTypeOf(""));
  return media;
}

std::optional<std::string> ReadWholeFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return text.str();
}

// A relative asset path is safe when every segment is a plain name: no "", ".", ".." or
// hidden file, no backslash or NUL.
bool IsPlainRelativePath(std::string_view relative) {
  std::size_t start = 0;
  while (start <= relative.size()) {
    std::size_t end = relative.find('/', start);
    if (end == std::string_view::npos) end = relative.size();
    const std::string_view segment = relative.substr(start, end - start);
    if (segment.empty() || segment.front() == '.' ||
        segment.find_first_of(std::string_view("\\\0", 2)) != std::string_view::npos) {
      return false;
    }
    start = end + 1;
  }
  return true;
}

// Why a sign-in must not set the cookie, "" when it may. A link opened from a terminal, typed
// or pasted is a navigation with Sec-Fetch-Site: none; one followed from another site's page is
// cross-site or same-site (login CSRF: it would sign the browser in as someone else).
std::string SignInRefusal(const RoutedRequest& request) {
  if (request.http.method == "POST") return CrossOriginReason(request.http);
  const std::string_view fetch_site = request.http.Header("sec-fetch-site");
  if (fetch_site == "none" || fetch_site == "same-origin") return "";
  return "a sign-in link is accepted only when opened directly (typed, pasted or opened from a "
         "terminal: Sec-Fetch-Site: none), not followed from a page (Sec-Fetch-Site: " +
         std::string(fetch_site.empty() ? "absent" : fetch_site) +
         "); paste it into the address bar or use the form at /login";
}

class WebRoutes {
 public:
  WebRoutes(ServiceContext context, CallerRole caller_role)
      : context_(std::move(context)), caller_role_(std::move(caller_role)) {}

  HttpResponse Page(const RoutedRequest& request) const {
    StatusOr<std::optional<storage::Role>> role = caller_role_(request.http);
    if (!role.ok()) return ProblemResponse(500, role.status().message(), request.http.target);
    if (!*role) return Redirect("/login");
    HttpResponse response = File("index.html", request);
    // The page is shown only to a signed-in browser: no shared cache may keep it.
    if (response.status == 200) response.SetHeader("Cache-Control", "private, no-cache");
    return response;
  }

  // GET /login: the form, or with ?token= (the link furrowd prints) the same as a POST.
  HttpResponse LoginForm(const RoutedRequest& request) const {
    auto token = request.query.find("token");
    if (token != request.query.end()) return SignIn(token->second, request);
    HttpResponse response = File("login.html", request);
    if (response.status == 200) response.SetHeader("Cache-Control", "no-cache");
    return response;
  }

  HttpResponse LoginPost(const RoutedRequest& request) const {
    std::string_view type = request.http.Header("content-type");
    type = type.substr(0, type.find(';'));
    if (type != "application/x-www-form-urlencoded") {
      HttpResponse problem = ProblemResponse(
          415, "send the login form as application/x-www-form-urlencoded", request.http.target);
      problem.SetHeader("Accept-Post", "application/x-www-form-urlencoded");
      return problem;
    }
    std::map<std::string, std::string> form;
    if (!ParseFormEncoded(request.http.body, &form)) {
      return ProblemResponse(400, "the form is not valid percent-encoding", request.http.target);
    }
    return SignIn(form["token"], request);
  }

  // POST /logout: ends the browser's session (from furrowd's own page only) and drops the
  // cookie.
  HttpResponse Logout(const RoutedRequest& request) const {
    const Credential credential = RequestCredential(request.http);
    if (credential.kind == Credential::Kind::kSession) {
      const std::string reason = CrossOriginReason(request.http);
      if (!reason.empty()) return ProblemResponse(403, reason, request.http.target);
      Status ended = EndSession(context_, credential.secret);
      if (!ended.ok()) return StoreProblem(ended, request);
    }
    HttpResponse response = Redirect("/login");
    response.SetHeader("Set-Cookie", SessionCookie(context_.options, request.http, ""));
    return response;
  }

  HttpResponse Asset(const RoutedRequest& request) const {
    const std::string& relative = request.path_params.at("path");
    HttpResponse response = File(relative, request);
    if (response.status == 200 || response.status == 304) {
      const bool vendored = relative.rfind("vendor/", 0) == 0;
      response.SetHeader("Cache-Control", vendored ? kVendorCache : "no-cache");
    }
    return response;
  }

 private:
  // A valid token starts a session: the cookie gets its id, never the token. The browser's
  // previous session, if any, ends.
  HttpResponse SignIn(const std::string& token, const RoutedRequest& request) const {
    const std::string refusal = SignInRefusal(request);
    if (!refusal.empty()) return ProblemResponse(403, refusal, request.http.target);
    StatusOr<storage::TokenRecord> record = context_.store().FindTokenByHash(Sha256Hex(token));
    if (!record.ok()) {
      if (record.status().code() != StatusCode::kNotFound) {
        return StoreProblem(record.status(), request);
      }
      HttpResponse response = LoginFormWithError(request);
      response.SetHeader("Cache-Control", "no-store");
      return response;
    }
    StatusOr<std::string> session = CreateSession(context_, record->id);
    if (!session.ok()) return StoreProblem(session.status(), request);
    const Credential previous = RequestCredential(request.http);
    if (previous.kind == Credential::Kind::kSession) {
      if (Status ended = EndSession(context_, previous.secret); !ended.ok()) {
        return StoreProblem(ended, request);
      }
    }
    HttpResponse response = Redirect("/");
    response.SetHeader("Set-Cookie", SessionCookie(context_.options, request.http, *session));
    return response;
  }

  // The login page with its error message shown (login.html hides #login-error).
  HttpResponse LoginFormWithError(const RoutedRequest& request) const {
    HttpResponse response = File("login.html", request);
    if (response.status != 200) return response;
    response.status = 401;
    const std::size_t id = response.body.find("id=\"login-error\"");
    const std::size_t tag_begin = id == std::string::npos ? id : response.body.rfind('<', id);
    const std::size_t tag_end = id == std::string::npos ? id : response.body.find('>', id);
    if (tag_begin != std::string::npos && tag_end != std::string::npos) {
      std::string tag = response.body.substr(tag_begin, tag_end - tag_begin);
      const std::size_t hidden = tag.find(" hidden");
      if (hidden != std::string::npos) {
        tag.erase(hidden, 7);
        response.body.replace(tag_begin, tag_end - tag_begin, tag);
      }
    }
    return response;
  }

  static HttpResponse Redirect(const std::string& location) {
    HttpResponse response;
    response.status = 303;
    response.SetHeader("Location", location);
    response.SetHeader("Cache-Control", "no-store");
    return response;
  }

  // The file at `relative` under the web dir with its content type and ETag; 304 when the
  // client has it; a 404 problem when it is missing or names anything outside the web dir.
  HttpResponse File(const std::string& relative, const RoutedRequest& request) const {
    auto missing = [&] {
      return ProblemResponse(404, "no dashboard file " + relative, request.http.target);
    };
    if (!IsPlainRelativePath(relative)) return missing();
    std::error_code ec;
    const fs::path root = fs::canonical(context_.options.web_dir, ec);
    if (ec) return missing();
    const fs::path file = fs::canonical(root / relative, ec);
    // A symbolic link inside the web dir must not lead out of it either.
    const std::string root_text = root.string() + "/";
    if (ec || file.string().rfind(root_text, 0) != 0 || !fs::is_regular_file(file, ec)) {
      return missing();
    }
    std::optional<std::string> body = ReadWholeFile(file);
    if (!body) return missing();
    const std::string etag = Sha256Hex(*body).substr(0, 32);
    if (auto not_modified = NotModified(request, etag)) return *not_modified;
    HttpResponse response = JsonResponse(200, std::move(*body), MediaTypeOf(relative));
    SetETag(&response, etag);
    response.SetHeader("Referrer-Policy", "no-referrer");
    if (MediaTypeOf(relative).rfind("text/html", 0) == 0) {
      response.SetHeader("Content-Security-Policy", kPagePolicy);
    }
    return response;
  }

  const ServiceContext context_;
  const CallerRole caller_role_;
};

}  // namespace

void AddWebRoutes(const ServiceContext& context, CallerRole caller_role,
                  std::vector<Route>* routes) {
  if (context.options.web_dir.empty()) return;
  auto web = std::make_shared<const WebRoutes>(context, std::move(caller_role));
  routes->push_back({"GET",
                     "/",
                     std::nullopt,
                     "The dashboard page (needs the furrow_session cookie or a bearer token; "
                     "otherwise 303 to /login)",
                     {200, 303, 404},
                     "",
                     "",
                     {},
                     [web](const RoutedRequest& r) { return web->Page(r); },
                     nullptr,
                     {{"text/html", "", "the dashboard page"}}});
  routes->push_back({"GET",
                     "/login",
                     std::nullopt,
                     "The dashboard's login form; with ?token= (opened directly: "
                     "Sec-Fetch-Site: none) it signs in like the POST",
                     {200, 303, 401, 403, 404},
                     "",
                     "",
                     {},
                     [web](const RoutedRequest& r) { return web->LoginForm(r); },
                     nullptr,
                     {{"text/html", "", "the login form", {401}}}});
  routes->push_back({"POST",
                     "/login",
                     std::nullopt,
                     "Sign in with a form field token= from furrowd's own page: starts a session, "
                     "sets its HttpOnly, SameSite=Strict furrow_session cookie and redirects to / "
                     "(303), or shows the form again (401)",
                     {303, 400, 401, 403, 415},
                     "",
                     "",
                     {},
                     [web](const RoutedRequest& r) { return web->LoginPost(r); },
                     nullptr,
                     {{"text/html", "", "the login form, shown again", {401}}}});
  routes->push_back({"POST",
                     "/logout",
                     std::nullopt,
                     "Sign out from furrowd's own page: ends the session, removes the cookie and "
                     "redirects to /login (303)",
                     {303, 403},
                     "",
                     "",
                     {},
                     [web](const RoutedRequest& r) { return web->Logout(r); }});
  routes->push_back({"GET",
                     "/static/{path...}",
                     std::nullopt,
                     "The dashboard's static files (scripts, styles, vendored libraries)",
                     {200, 304, 404},
                     "",
                     "",
                     {},
                     [web](const RoutedRequest& r) { return web->Asset(r); },
                     nullptr,
                     AssetMedia()});
}

}  // namespace furrow::api
