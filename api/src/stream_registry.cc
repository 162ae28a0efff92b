#include "stream_registry.h"

#include <algorithm>
#include <map>
#include <mutex>
#include <unordered_map>
#include <utility>
#include <vector>

namespace furrow::api {

struct StreamRegistry::State {
  struct Entry {
    std::string credential_key;
    std::string address;
    std::function<bool()> authorized;
    std::weak_ptr<ResponseStream> stream;  // empty until the stream starts
  };

  State(int max_per_credential, int max_per_address)
      : max_per_credential(std::max(1, max_per_credential)),
        max_per_address(std::max(1, max_per_address)) {}

  const int max_per_credential;
  const int max_per_address;
  std::mutex mu;
  uint64_t next_id = 1;                                     // guarded by mu
  std::map<uint64_t, Entry> entries;                        // guarded by mu
  std::unordered_map<std::string, int> open_by_credential;  // guarded by mu
  std::unordered_map<std::string, int> open_by_address;     // guarded by mu

  static void Count(std::unordered_map<std::string, int>& counts, const std::string& key,
                    int delta) {
    if (key.empty()) return;
    int& count = counts[key];
    count += delta;
    if (count <= 0) counts.erase(key);
  }
  static int Open(const std::unordered_map<std::string, int>& counts, const std::string& key) {
    auto it = counts.find(key);
    return key.empty() || it == counts.end() ? 0 : it->second;
  }

  void Remove(uint64_t id) {
    std::function<bool()> authorized;  // destroyed outside the lock
    std::lock_guard<std::mutex> lock(mu);
    auto it = entries.find(id);
    if (it == entries.end()) return;
    Count(open_by_credential, it->second.credential_key, -1);
    Count(open_by_address, it->second.address, -1);
    authorized = std::move(it->second.authorized);
    entries.erase(it);
  }
};

namespace {

// One counted stream: the count ends when the last copy goes (the stream ended, or the
// response that would have started it was dropped).
class Lease {
 public:
  Lease(std::shared_ptr<StreamRegistry::State> state, uint64_t id)
      : state_(std::move(state)), id_(id) {}
  ~Lease() { state_->Remove(id_); }
  Lease(const Lease&) = delete;
  Lease& operator=(const Lease&) = delete;

  void Attach(const std::shared_ptr<ResponseStream>& stream) {
    std::lock_guard<std::mutex> lock(state_->mu);
    auto it = state_->entries.find(id_);
    if (it != state_->entries.end()) it->second.stream = stream;
  }

 private:
  const std::shared_ptr<StreamRegistry::State> state_;
  const uint64_t id_;
};

}  // namespace

StreamRegistry::StreamRegistry(int max_per_credential, int max_per_address)
    : state_(std::make_shared<State>(max_per_credential, max_per_address)) {}

StreamRegistry::~StreamRegistry() = default;

std::optional<HttpResponse> StreamRegistry::Open(const std::string& credential_key,
                                                 const std::string& address,
                                                 std::string_view instance,
                                                 std::function<bool()> authorized,
                                                 HttpResponse* response) {
  std::string refused;
  uint64_t id = 0;
  {
    std::lock_guard<std::mutex> lock(state_->mu);
    if (State::Open(state_->open_by_credential, credential_key) >= state_->max_per_credential) {
      refused = "this token already has " + std::to_string(state_->max_per_credential) +
                " open event streams, the most one token may hold; close one and retry";
    } else if (State::Open(state_->open_by_address, address) >= state_->max_per_address) {
      refused = "the address " + address + " already has " +
                std::to_string(state_->max_per_address) +
                " open event streams, the most one address may hold; close one and retry";
    } else {
      id = state_->next_id++;
      State::Count(state_->open_by_credential, credential_key, +1);
      State::Count(state_->open_by_address, address, +1);
      state_->entries.emplace(id, State::Entry{credential_key, address, std::move(authorized), {}});
    }
  }
  if (!refused.empty()) {
    HttpResponse problem = ProblemResponse(429, refused, instance);
    problem.SetHeader("Retry-After", std::to_string(kRetryAfter_s));
    return problem;
  }
  auto lease = std::make_shared<Lease>(state_, id);
  response->start_stream = [inner = std::move(response->start_stream),
                            lease](std::shared_ptr<ResponseStream> stream) {
    lease->Attach(stream);
    stream->Hold(lease);
    inner(std::move(stream));
  };
  return std::nullopt;
}

void StreamRegistry::EndRevoked() {
  std::vector<std::pair<std::function<bool()>, std::weak_ptr<ResponseStream>>> open;
  {
    std::lock_guard<std::mutex> lock(state_->mu);
    for (const auto& [id, entry] : state_->entries) {
      if (!entry.stream.expired()) open.emplace_back(entry.authorized, entry.stream);
    }
  }
  // Outside the lock: the check reads the token store.
  for (auto& [authorized, weak] : open) {
    if (authorized()) continue;
    if (std::shared_ptr<ResponseStream> stream = weak.lock()) stream->Close();
  }
}

std::string PeerAddress(std::string_view peer) {
  if (!peer.empty() && peer.front() == '[') {
    const std::size_t close = peer.find(']');
    return std::string(close == std::string_view::npos ? peer : peer.substr(1, close - 1));
  }
  return std::string(peer.substr(0, peer.rfind(':')));
}

}  // namespace furrow::api
