// Shared by the libFuzzer targets: a failed property is a finding, reported on stderr and turned
// into a crash (abort) so that libFuzzer saves the input.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

#include "api/codec.h"

namespace furrow::fuzz {

[[noreturn]] inline void Fail(const std::string& what) {
  std::fprintf(stderr, "FUZZ FINDING: %s\n", what.c_str());
  std::abort();
}

inline void Check(bool ok, const std::string& what) {
  if (!ok) Fail(what);
}

// codec.h's error contract: a documented code (never kInternal, which means an exception escaped
// a decoder), an RFC 6901 pointer, and a non-empty one-line detail.
inline void CheckApiError(const api::ApiError& error, const char* decoder) {
  const std::string where = std::string(decoder) + ": " + error.ToString();
  Check(error.code != StatusCode::kInternal, "internal error from " + where);
  Check(error.code == StatusCode::kInvalidArgument || error.code == StatusCode::kOutOfRange,
        "undocumented status code from " + where);
  Check(error.pointer.empty() || error.pointer[0] == '/', "pointer is not RFC 6901 in " + where);
  Check(!error.detail.empty(), "empty detail from " + std::string(decoder));
  Check(error.detail.find('\n') == std::string::npos, "detail is not one line in " + where);
}

// The JSON document of a fuzz input; nullopt once ParseJson's refusal was checked.
inline std::optional<nlohmann::json> ParseInput(const std::uint8_t* data, std::size_t size) {
  api::ApiResult<nlohmann::json> json =
      api::ParseJson(std::string_view(reinterpret_cast<const char*>(data), size));
  if (json.ok()) return *json;
  CheckApiError(json.error(), "ParseJson");
  return std::nullopt;
}

}  // namespace furrow::fuzz
