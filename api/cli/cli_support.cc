#include "cli_support.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <iostream>

namespace furrow::cli {

int Fail(const char* command, int code, std::string message) {
  std::replace(message.begin(), message.end(), '\n', ' ');
  std::cerr << "furrow " << command << ": " << message << "\n";
  return code;
}

std::optional<std::uint64_t> ParseSeed(const std::string& text) {
  const bool digits = !text.empty() && std::all_of(text.begin(), text.end(),
                                                   [](char c) { return c >= '0' && c <= '9'; });
  if (!digits) return std::nullopt;
  errno = 0;
  const unsigned long long value = std::strtoull(text.c_str(), nullptr, 10);
  if (errno == ERANGE) return std::nullopt;
  return static_cast<std::uint64_t>(value);
}

std::optional<int> ParseArgs(CLI::App& app, const char* command,
                             const std::vector<std::string>& args) {
  try {
    std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 wants them reversed
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    return Fail(command, 2, e.what());
  }
  return std::nullopt;
}

}  // namespace furrow::cli
