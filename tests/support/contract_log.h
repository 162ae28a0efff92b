// The contract log: every response a test's HttpClient receives for a Request(), written down so
// that tests/contract/validate_responses.mjs can check it against the served OpenAPI document
// (ctest's contract_check, after the server tests).
//
// Contract: when the environment variable FURROW_CONTRACT_LOG names a directory (created when
// missing), RecordExchange() appends one JSON line to DIR/responses-<pid>.jsonl: method, target
// (path and query as sent), status, content_type and body_bytes, plus body (the text) when the
// content type is JSON (application/json or a +json type). One file per process and one write()
// per line on an O_APPEND descriptor, so the test processes ctest runs in parallel, and the
// threads of one, never interleave. Unset: nothing is written. Recording never fails a test: a
// write error goes to stderr.
#pragma once

#include <string>

#include "support/http_client.h"

namespace furrow::testing {

void RecordExchange(const std::string& method, const std::string& target,
                    const ClientResponse& response);

}  // namespace furrow::testing
