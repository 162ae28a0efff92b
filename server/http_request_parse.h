// Internal to the server library: one HTTP/1.1 request parsed from bytes in memory, exactly as
// furrowd's transport parses it off a socket (the same Beast parser, header and body limits,
// and the same translation into an api::HttpRequest). For the libFuzzer target and tests; the
// implementation lives in http_server.cc so that Boost.Beast stays in one translation unit.
//
// Contract: parses the first request in `bytes` (pipelined bytes after it are ignored). Errors:
// kOutOfRange when the header exceeds options.max_header_bytes or the body
// options.max_body_bytes (furrowd answers 431 / 413), kInvalidArgument for bytes that are not
// HTTP/1.1 or end before the request is complete (furrowd answers 400 or waits for more).
// Never throws.
#pragma once

#include <string_view>

#include "api/http.h"
#include "engine/status.h"
#include "server/http_server.h"

namespace furrow::server {

struct ParsedHttpRequest {
  api::HttpRequest request;  // peer left empty
  bool keep_alive = true;
  unsigned version = 11;  // 10 or 11
};

StatusOr<ParsedHttpRequest> ParseHttpRequest(std::string_view bytes,
                                             const HttpServerOptions& options = {});

}  // namespace furrow::server
