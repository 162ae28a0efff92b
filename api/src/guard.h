// GuardExceptions(): the api library's promise that nothing throws, for one call. Private to the
// api library.
#pragma once

#include <exception>
#include <string>

#include "api/codec.h"

namespace furrow::api {

// Runs f (returning an ApiResult), turning a stray exception (bad_alloc on a huge document, one
// from a library) into a kInternal error with pointer "" whose detail starts with `what`.
template <typename F>
auto GuardExceptions(const char* what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::exception& e) {
    std::string detail = std::string(what) + ": " + e.what();
    for (char& c : detail) {
      if (c == '\n' || c == '\r') c = ' ';  // a detail is one line
    }
    return ApiError{StatusCode::kInternal, "", detail};
  }
}

}  // namespace furrow::api
