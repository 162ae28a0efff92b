// The dashboard's routes: the page at / (for a request with a valid token, else a redirect to
// the login), the login form and its POST (which set the token cookie), and the static assets
// under ServiceOptions::web_dir. The assets are open: they hold no data; the API calls the page
// makes are authorised like any other.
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

// A verified token is a generated one ("fw_" + base64url); only such values go into a cookie.
bool IsCookieSafe(std::string_view token) {
  if (token.empty() || token.size() > 200) return false;
  for (char c : token) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

class WebRoutes {
 public:
  WebRoutes(std::string web_dir, TokenVerifier verify)
      : web_dir_(std::move(web_dir)), verify_(std::move(verify)) {}

  HttpResponse Page(const RoutedRequest& request) const {
    std::optional<HttpResponse> failed;
    if (!Valid(RequestToken(request.http), request, &failed)) {
      return failed ? *failed : Redirect("/login");
    }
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
  // True for a token with a role; a store failure leaves a 500 problem in *failed.
  bool Valid(const std::string& token, const RoutedRequest& request,
             std::optional<HttpResponse>* failed) const {
    if (token.empty()) return false;
    StatusOr<std::optional<storage::Role>> role = verify_(token);
    if (!role.ok()) {
      *failed = ProblemResponse(500, role.status().message(), request.http.target);
      return false;
    }
    return role->has_value();
  }

  HttpResponse SignIn(const std::string& token, const RoutedRequest& request) const {
    std::optional<HttpResponse> failed;
    if (!IsCookieSafe(token) || !Valid(token, request, &failed)) {
      if (failed) return *failed;
      HttpResponse response = LoginFormWithError(request);
      response.SetHeader("Cache-Control", "no-store");
      return response;
    }
    HttpResponse response = Redirect("/");
    // HttpOnly: page scripts cannot read it; SameSite=Strict: other sites' pages cannot make
    // the browser send it (no cross-site request forgery with it). A session cookie.
    response.SetHeader("Set-Cookie", std::string(kTokenCookie) + "=" + token +
                                         "; Path=/; HttpOnly; SameSite=Strict");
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
    const fs::path root = fs::canonical(web_dir_, ec);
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

  const std::string web_dir_;
  const TokenVerifier verify_;
};

}  // namespace

void AddWebRoutes(const ServiceContext& context, TokenVerifier verify, std::vector<Route>* routes) {
  if (context.options.web_dir.empty()) return;
  auto web = std::make_shared<const WebRoutes>(context.options.web_dir, std::move(verify));
  routes->push_back({"GET",
                     "/",
                     std::nullopt,
                     "The dashboard page (needs the furrow_token cookie or a bearer token; "
                     "otherwise 303 to /login)",
                     {200, 303, 404},
                     "",
                     "",
                     {},
                     [web](const RoutedRequest& r) { return web->Page(r); }});
  routes->push_back({"GET",
                     "/login",
                     std::nullopt,
                     "The dashboard's login form; with ?token= it signs in like the POST",
                     {200, 303, 401, 404},
                     "",
                     "",
                     {},
                     [web](const RoutedRequest& r) { return web->LoginForm(r); }});
  routes->push_back({"POST",
                     "/login",
                     std::nullopt,
                     "Sign in with a form field token=: sets the HttpOnly, SameSite=Strict "
                     "furrow_token cookie and redirects to / (303), or shows the form again (401)",
                     {303, 400, 401, 415},
                     "",
                     "",
                     {},
                     [web](const RoutedRequest& r) { return web->LoginPost(r); }});
  routes->push_back({"GET",
                     "/static/{path...}",
                     std::nullopt,
                     "The dashboard's static files (scripts, styles, vendored libraries)",
                     {200, 304, 404},
                     "",
                     "",
                     {},
                     [web](const RoutedRequest& r) { return web->Asset(r); }});
}

}  // namespace furrow::api
