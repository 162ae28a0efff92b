#include "support/contract_log.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string_view>

namespace furrow::testing {
namespace {

// The media type without parameters, lower-cased ("application/json; charset=utf-8" ->
// "application/json").
std::string MediaType(std::string_view content_type) {
  std::string type(content_type.substr(0, content_type.find(';')));
  while (!type.empty() && type.back() == ' ') type.pop_back();
  for (char& c : type) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return type;
}

bool IsJsonMediaType(const std::string& type) {
  constexpr std::string_view kSuffix = "+json";
  return type == "application/json" ||
         (type.size() > kSuffix.size() &&
          type.compare(type.size() - kSuffix.size(), kSuffix.size(), kSuffix) == 0);
}

// One write() for the whole line: the kernel appends it to a regular file in one piece, never
// interleaved with another writer's. A short write (a full disk) is continued, then reported.
bool AppendLine(const std::string& path, const std::string& line) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  std::string_view rest = line;
  bool ok = true;
  while (ok && !rest.empty()) {
    const ssize_t n = ::write(fd, rest.data(), rest.size());
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) rest.remove_prefix(static_cast<size_t>(n));
  }
  return ::close(fd) == 0 && ok;
}

}  // namespace

void RecordExchange(const std::string& method, const std::string& target,
                    const ClientResponse& response) {
  const char* directory = std::getenv("FURROW_CONTRACT_LOG");
  if (directory == nullptr || *directory == '\0') return;
  const std::string content_type = MediaType(response.Header("Content-Type"));
  nlohmann::json entry = {{"method", method},
                          {"target", target},
                          {"status", response.status},
                          {"content_type", content_type},
                          {"body_bytes", response.body.size()}};
  if (IsJsonMediaType(content_type)) entry["body"] = response.body;
  // Bodies are test data and may hold any bytes: replace invalid UTF-8 rather than throw.
  const std::string line =
      entry.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  ::mkdir(directory, 0755);  // EEXIST is the usual outcome
  const std::string path =
      std::string(directory) + "/responses-" + std::to_string(::getpid()) + ".jsonl";
  if (!AppendLine(path, line)) {
    std::fprintf(stderr, "contract log: cannot append to %s: %s\n", path.c_str(),
                 std::strerror(errno));
  }
}

}  // namespace furrow::testing
