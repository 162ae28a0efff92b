// Helpers for the fault tests (crash safety, disk full): a small tmpfs at a temporary directory
// with a filler file that takes its free space, and an offline look at a SQLite database file.
//
// Contract:
//  - SmallTmpfs::Mount() mounts a tmpfs of `size_bytes` at a fresh directory under the temp dir
//    and fails with the reason when that is not permitted (not root, no CAP_SYS_ADMIN), for the
//    caller to skip. The mount is made in a private mount namespace of the calling thread: that
//    thread, the threads and child processes (furrowd) it starts afterwards see it, nothing else
//    does, and it vanishes with them even when the test is killed. The destructor (on the same
//    thread) removes the filler, unmounts (lazily when still busy), returns the thread to its
//    former mount namespace and removes the directory.
//  - Fill(leave_bytes) grows the filler until at most `leave_bytes` are free (all of them with
//    0: it writes until ENOSPC); Unfill() deletes it, returning the space.
//  - OfflineDatabase opens a database file read-only, from the test process: it never
//    checkpoints or deletes the WAL on close, so that after a crash the next daemon start
//    recovers the file exactly as the crash left it (beside a running daemon it is one more WAL
//    reader, which neither blocks nor writes). Text() and Int() answer the first column of the
//    first row.
#pragma once

#include <fcntl.h>
#include <sched.h>
#include <sqlite3.h>
#include <sys/mount.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "engine/status.h"

namespace furrow::testing {

class SmallTmpfs {
 public:
  static StatusOr<std::unique_ptr<SmallTmpfs>> Mount(int64_t size_bytes) {
    std::string pattern = (std::filesystem::temp_directory_path() / "furrow-tmpfs-XXXXXX");
    if (mkdtemp(pattern.data()) == nullptr) {
      return Status::Internal(std::string("mkdtemp: ") + std::strerror(errno));
    }
    std::unique_ptr<SmallTmpfs> fs(new SmallTmpfs(pattern));
    auto refused = [&](const std::string& what) {
      return Status(
          StatusCode::kFailedPrecondition,
          what + ": " + std::strerror(errno) + " (the disk-full tests need root or CAP_SYS_ADMIN)");
    };
    fs->former_namespace_ = open("/proc/thread-self/ns/mnt", O_RDONLY | O_CLOEXEC);
    if (fs->former_namespace_ < 0) return refused("cannot open this thread's mount namespace");
    // Private propagation: the mount must not leak into the namespace we came from.
    if (unshare(CLONE_NEWNS) != 0 ||
        mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) {
      return refused("cannot make a private mount namespace");
    }
    const std::string options = "size=" + std::to_string(size_bytes) + ",mode=0700";
    if (mount("tmpfs", pattern.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, options.c_str()) != 0) {
      return refused("cannot mount a tmpfs at " + pattern);
    }
    fs->mounted_ = true;
    return fs;
  }

  ~SmallTmpfs() {
    Unfill();
    if (mounted_ && umount(path_.c_str()) != 0) umount2(path_.c_str(), MNT_DETACH);
    if (former_namespace_ >= 0) {
      setns(former_namespace_, CLONE_NEWNS);
      close(former_namespace_);
    }
    rmdir(path_.c_str());
  }
  SmallTmpfs(const SmallTmpfs&) = delete;
  SmallTmpfs& operator=(const SmallTmpfs&) = delete;

  const std::string& path() const { return path_; }

  int64_t FreeBytes() const {
    struct statvfs fs {};
    if (statvfs(path_.c_str(), &fs) != 0) return -1;
    return static_cast<int64_t>(fs.f_bavail) * static_cast<int64_t>(fs.f_frsize);
  }

  Status Fill(int64_t leave_bytes) {
    const int fd = open(FillerPath().c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0600);
    if (fd < 0) return Status::Internal(std::string("open filler: ") + std::strerror(errno));
    const std::vector<char> chunk(64 * 1024, 'f');
    Status status;
    for (int64_t want = FreeBytes() - leave_bytes; want > 0; want = FreeBytes() - leave_bytes) {
      const size_t size = static_cast<size_t>(std::min<int64_t>(want, chunk.size()));
      const ssize_t wrote = write(fd, chunk.data(), size);
      if (wrote < 0 && errno == ENOSPC) break;
      if (wrote <= 0) {
        status = Status::Internal(std::string("write filler: ") + std::strerror(errno));
        break;
      }
    }
    close(fd);
    return status;
  }

  void Unfill() { unlink(FillerPath().c_str()); }

 private:
  explicit SmallTmpfs(std::string path) : path_(std::move(path)) {}
  std::string FillerPath() const { return path_ + "/filler"; }

  std::string path_;
  int former_namespace_ = -1;
  bool mounted_ = false;
};

class OfflineDatabase {
 public:
  explicit OfflineDatabase(const std::string& path) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
      error_ = "cannot open " + path + ": " + sqlite3_errmsg(db_);
      return;
    }
    sqlite3_db_config(db_, SQLITE_DBCONFIG_NO_CKPT_ON_CLOSE, 1, nullptr);
  }
  ~OfflineDatabase() { sqlite3_close(db_); }
  OfflineDatabase(const OfflineDatabase&) = delete;
  OfflineDatabase& operator=(const OfflineDatabase&) = delete;

  // "ok" for a sound file; otherwise integrity_check's first finding (or the open error).
  std::string IntegrityCheck() { return Text("PRAGMA integrity_check"); }

  StatusOr<std::string> TextOrError(const std::string& sql) {
    if (!error_.empty()) return Status::Internal(error_);
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
      return Status::Internal(sql + ": " + sqlite3_errmsg(db_));
    }
    const int rc = sqlite3_step(stmt);
    std::string value;
    if (rc == SQLITE_ROW && sqlite3_column_text(stmt, 0) != nullptr) {
      value = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    }
    sqlite3_finalize(stmt);
    if (rc != SQLITE_ROW && rc != SQLITE_DONE) {
      return Status::Internal(sql + ": " + sqlite3_errstr(rc));
    }
    return value;
  }
  std::string Text(const std::string& sql) {
    StatusOr<std::string> value = TextOrError(sql);
    return value.ok() ? *value : value.status().ToString();
  }
  int64_t Int(const std::string& sql) {
    StatusOr<std::string> value = TextOrError(sql);
    return value.ok() && !value->empty() ? std::stoll(*value) : -1;
  }

 private:
  sqlite3* db_ = nullptr;
  std::string error_;
};

}  // namespace furrow::testing
