// The problem types' pages: /docs/problems lists them, /docs/problems/<slug> says when furrowd
// sends each and what to do. Both are built from ProblemTypes(), as the problems' `type` is.
#include <string>

#include "markup.h"
#include "routes.h"

namespace furrow::api {
namespace {

// `code` spans of the table's text as <code>.
std::string WithCode(const std::string& text) {
  std::string out;
  bool open = false;
  for (char c : text) {
    if (c == '`') {
      out += open ? "</code>" : "<code>";
      open = !open;
    } else {
      out += c;
    }
  }
  return out;
}

HttpResponse Page(const std::string& title, const std::string& body) {
  HttpResponse response;
  response.status = 200;
  response.SetHeader("Content-Type", "text/html; charset=utf-8");
  response.body = "<!doctype html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\"><title>" +
                  EscapeMarkup(title) + "</title></head>\n<body>\n" + body + "</body>\n</html>\n";
  return response;
}

constexpr char kAbout[] =
    "<p>furrowd answers errors with <code>application/problem+json</code> (RFC 9457): "
    "<code>type</code> (this page's path), <code>title</code>, <code>status</code>, "
    "<code>detail</code> (what was wrong, one line), <code>instance</code> (the request's "
    "target) and, for a bad member of a JSON body, <code>pointer</code> (RFC 6901).</p>\n";

HttpResponse ProblemIndex() {
  std::string list = "<h1>furrowd's problem types</h1>\n" + std::string(kAbout) + "<ul>\n";
  for (const ProblemType& type : ProblemTypes()) {
    list += "<li><a href=\"" + ProblemTypeUri(type.status) + "\">" + std::to_string(type.status) +
            " " + ReasonPhrase(type.status) + "</a></li>\n";
  }
  return Page("furrowd's problem types", list + "</ul>\n");
}

HttpResponse ProblemPage(const RoutedRequest& request) {
  const std::string& slug = request.path_params.at("slug");
  for (const ProblemType& type : ProblemTypes()) {
    if (ProblemTypeSlug(type.status) != slug) continue;
    const std::string title = std::to_string(type.status) + " " + ReasonPhrase(type.status);
    return Page(title + " (furrowd problem type)",
                "<h1>" + EscapeMarkup(title) + "</h1>\n<p>" + WithCode(EscapeMarkup(type.when)) +
                    "</p>\n" + kAbout +
                    "<p><a href=\"/docs/problems\">All problem types</a></p>\n");
  }
  return ProblemResponse(404, "no problem type \"" + slug + "\" (see /docs/problems)",
                         request.http.target);
}

}  // namespace

void AddProblemRoutes(std::vector<Route>* routes) {
  const std::vector<ResponseMedia> html = {{"text/html", "", "the page"}};
  routes->push_back({"GET",
                     "/docs/problems",
                     std::nullopt,
                     "The problem types furrowd sends, each linked to its page",
                     {200},
                     "",
                     "",
                     {},
                     [](const RoutedRequest&) { return ProblemIndex(); },
                     nullptr,
                     html});
  routes->push_back({"GET",
                     "/docs/problems/{slug}",
                     std::nullopt,
                     "A problem type's page: when furrowd sends it and what to do",
                     {200, 404},
                     "",
                     "",
                     {},
                     ProblemPage,
                     nullptr,
                     html});
}

}  // namespace furrow::api
