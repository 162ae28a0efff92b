// TestCerts: a DDS Security folder for tests, made by the real deploy/dds-security/make-certs.sh
// in a fresh temporary directory (removed again by the destructor).
//
// Contract: ok() is true when the script exited 0 within its time limit; dir() then holds the
// CAs, furrowd's identity and one identity per robot id given, and the signed governance and
// permissions documents. log() is the script's output, for failure messages. Needs
// FURROW_SOURCE_DIR (the test targets define it) and the openssl command.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace furrow::testing {

class TestCerts {
 public:
  explicit TestCerts(const std::vector<std::string>& robot_ids) {
    std::string pattern = ::testing::TempDir() + "furrow-certs-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) return;
    dir_ = pattern + "/certs";
    std::string command =
        "timeout 120 bash '" FURROW_SOURCE_DIR "/deploy/dds-security/make-certs.sh' '" + dir_ + "'";
    for (const std::string& id : robot_ids) command += " '" + id + "'";
    const std::string log_path = pattern + "/make-certs.log";
    ok_ = std::system((command + " >'" + log_path + "' 2>&1").c_str()) == 0;
    std::ifstream in(log_path);
    std::stringstream text;
    text << in.rdbuf();
    log_ = text.str();
  }
  ~TestCerts() {
    std::error_code ec;
    if (!dir_.empty()) std::filesystem::remove_all(std::filesystem::path(dir_).parent_path(), ec);
  }
  TestCerts(const TestCerts&) = delete;
  TestCerts& operator=(const TestCerts&) = delete;

  bool ok() const { return ok_; }
  const std::string& dir() const { return dir_; }
  const std::string& log() const { return log_; }

 private:
  std::string dir_;
  bool ok_ = false;
  std::string log_;
};

}  // namespace furrow::testing
