#include "progress_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace furrow::agent {

namespace {

using nlohmann::json;

constexpr const char* kFormatName = "furrow-agent-progress";

Status Errno(const std::string& what) {
  return Status::Internal(what + ": " + std::strerror(errno));
}

std::string DirectoryOf(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

Status SyncDirectory(const std::string& path) {
  const std::string dir = DirectoryOf(path);
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return Errno("open " + dir);
  const int rc = ::fsync(fd);
  ::close(fd);
  return rc == 0 ? Status::Ok() : Errno("fsync " + dir);
}

Status WriteAll(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return Errno("write");
    done += static_cast<std::size_t>(n);
  }
  return Status::Ok();
}

class Hasher {
 public:
  void Bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) hash_ = (hash_ ^ p[i]) * 1099511628211ull;
  }
  void Double(double v) { Bytes(&v, sizeof v); }
  void Int(int64_t v) { Bytes(&v, sizeof v); }
  uint64_t value() const { return hash_; }

 private:
  uint64_t hash_ = 14695981039346656037ull;
};

Status Missing(const char* member, const char* type) {
  return Status::InvalidArgument(std::string(member) + " missing or not " + type);
}

// Reads `member` of `j` into `out` when it has the JSON type `is`.
template <typename T>
Status Member(const json& j, const char* member, bool (json::*is)() const, const char* type,
              T* out) {
  auto it = j.find(member);
  if (it == j.end() || !((*it).*is)()) return Missing(member, type);
  *out = it->template get<T>();
  return Status::Ok();
}

}  // namespace

uint64_t OrderPathHash(const fleet::MissionOrder& order) {
  Hasher h;
  h.Int(static_cast<int64_t>(order.segments.size()));
  for (const Segment& s : order.segments) {
    h.Int(static_cast<int64_t>(s.type));
    h.Int(static_cast<int64_t>(s.kind));
    for (double v : {s.start.x(), s.start.y(), s.end.x(), s.end.y(), s.length_m, s.center.x(),
                     s.center.y(), s.radius_m, s.sweep_rad}) {
      h.Double(v);
    }
    h.Int(s.cell);
  }
  const RobotParams& r = order.robot;
  for (double v :
       {r.width_m, r.length_m, r.wheelbase_m, r.max_speed_mps, r.max_angular_speed_radps,
        r.min_turn_radius_m, r.cruise_speed_mps, r.max_accel_mps2, order.sample_step_m}) {
    h.Double(v);
  }
  return h.value();
}

Status WriteProgressFile(const std::string& path, const AgentProgress& p) {
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(p.path_hash));
  const json document = {{"format", kFormatName},
                         {"version", AgentProgress::kFormatVersion},
                         {"robot_id", p.robot_id},
                         {"mission_id", p.mission_id},
                         {"run_id", p.run_id},
                         {"dispatch_id", p.dispatch_id},
                         {"path_hash", hash},
                         {"path_s_m", p.path_s_m},
                         {"last_seq", p.last_seq},
                         {"steps", p.steps},
                         {"mission_time_s", p.mission_time_s},
                         {"progress", p.progress},
                         {"paused", p.paused},
                         {"restart_count", p.restart_count}};
  const std::string temp = path + ".tmp";
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Errno("open " + temp);
  Status status = WriteAll(fd, document.dump() + "\n");
  if (status.ok() && ::fsync(fd) != 0) status = Errno("fsync " + temp);
  ::close(fd);
  if (status.ok() && std::rename(temp.c_str(), path.c_str()) != 0) {
    status = Errno("rename " + temp);
  }
  if (!status.ok()) {
    std::remove(temp.c_str());
    return status;
  }
  return SyncDirectory(path);
}

StatusOr<AgentProgress> ReadProgressFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound("no progress file " + path);
  std::stringstream text;
  text << in.rdbuf();
  const json j = json::parse(text.str(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    return Status::InvalidArgument("truncated or not JSON");
  }
  if (j.value("format", "") != kFormatName) {
    return Status::InvalidArgument(std::string("not a ") + kFormatName + " file");
  }
  const json version = j.value("version", json());
  if (!version.is_number_integer() || version.get<int>() != AgentProgress::kFormatVersion) {
    return Status::InvalidArgument("format version " + version.dump() + ", this agent reads " +
                                   std::to_string(AgentProgress::kFormatVersion));
  }
  AgentProgress p;
  std::string hash;
  const auto is_int = &json::is_number_integer;
  const auto is_unsigned = &json::is_number_unsigned;
  const auto is_number = &json::is_number;
  for (Status s : {Member(j, "robot_id", &json::is_string, "a string", &p.robot_id),
                   Member(j, "mission_id", is_unsigned, "a positive integer", &p.mission_id),
                   Member(j, "run_id", is_unsigned, "a non-negative integer", &p.run_id),
                   Member(j, "dispatch_id", is_unsigned, "a non-negative integer", &p.dispatch_id),
                   Member(j, "path_hash", &json::is_string, "a string", &hash),
                   Member(j, "path_s_m", is_number, "a number", &p.path_s_m),
                   Member(j, "last_seq", is_int, "an integer", &p.last_seq),
                   Member(j, "steps", is_unsigned, "a non-negative integer", &p.steps),
                   Member(j, "mission_time_s", is_number, "a number", &p.mission_time_s),
                   Member(j, "progress", is_number, "a number", &p.progress),
                   Member(j, "paused", &json::is_boolean, "a boolean", &p.paused)}) {
    if (!s.ok()) return s;
  }
  if (j.contains("restart_count")) {
    if (Status s =
            Member(j, "restart_count", is_unsigned, "a non-negative integer", &p.restart_count);
        !s.ok()) {
      return s;
    }
  }
  char* end = nullptr;
  p.path_hash = std::strtoull(hash.c_str(), &end, 16);
  if (hash.size() != 16 || end != hash.c_str() + hash.size()) {
    return Missing("path_hash", "16 hex digits");
  }
  if (p.mission_id <= 0 || p.last_seq < -1 || !(p.path_s_m >= 0)) {
    return Status::InvalidArgument("mission_id, last_seq or path_s_m out of range");
  }
  return p;
}

Status RemoveProgressFile(const std::string& path) {
  if (std::remove(path.c_str()) != 0 && errno != ENOENT) return Errno("remove " + path);
  return SyncDirectory(path);
}

}  // namespace furrow::agent
