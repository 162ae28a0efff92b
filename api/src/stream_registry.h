// StreamRegistry: the service's open event streams, counted by credential and by client address.
// Private to the api library.
//
// Contract: Open() either refuses a new stream with a 429 problem (Retry-After) when its
// credential or its address already holds its limit of open streams, or wraps the response's
// start_stream so that the stream counts from Open() until it ends (or, when it never starts,
// until the response is dropped). EndRevoked() asks each open stream whether its request is
// still authorised and closes those that are not (after their queued bytes). Thread-safe; the
// registry may go before the streams it counted.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "api/http.h"

namespace furrow::api {

class StreamRegistry {
 public:
  // Limits below 1 are taken as 1.
  StreamRegistry(int max_per_credential, int max_per_address);
  ~StreamRegistry();
  StreamRegistry(const StreamRegistry&) = delete;
  StreamRegistry& operator=(const StreamRegistry&) = delete;

  // `credential_key` identifies the credential ("" for none: not counted per credential);
  // `address` is the client's address without the port ("" when unknown: not counted per
  // address). `authorized` answers, on EndRevoked(), whether the stream may go on.
  // Returns the 429 problem (for `instance`), or nullopt with *response's start_stream wrapped.
  std::optional<HttpResponse> Open(const std::string& credential_key, const std::string& address,
                                   std::string_view instance, std::function<bool()> authorized,
                                   HttpResponse* response);

  void EndRevoked();

  // How long a client refused a stream is told to wait (Retry-After).
  static constexpr int kRetryAfter_s = 10;

  struct State;  // shared with the streams' leases (stream_registry.cc)

 private:
  std::shared_ptr<State> state_;
};

// The address part of a peer "127.0.0.1:53422" or "[::1]:53422" ("127.0.0.1", "::1").
std::string PeerAddress(std::string_view peer);

}  // namespace furrow::api
