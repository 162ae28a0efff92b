// What the `furrow` subcommands share: one-line failures and CLI11 parsing.
//
// Contract: Fail() prints "furrow <command>: <message>" as exactly one line on stderr (newlines
// in the message become spaces) and returns `code`. ParseArgs() parses the subcommand's
// arguments; it returns nothing when the command should go on, 0 after printing the help, and 2
// (after Fail) on a bad flag.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace furrow::cli {

int Fail(const char* command, int code, std::string message);

// A seed flag's value: a non-negative decimal integer that fits 64 bits, or nothing.
std::optional<std::uint64_t> ParseSeed(const std::string& text);

std::optional<int> ParseArgs(CLI::App& app, const char* command,
                             const std::vector<std::string>& args);

}  // namespace furrow::cli
