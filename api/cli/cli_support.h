// What the `furrow` subcommands share: one-line failures and CLI11 parsing.
//
// Contract: Fail() prints "furrow <command>: <message>" as exactly one line on stderr (newlines
// in the message become spaces) and returns `code`. ParseArgs() parses the subcommand's
// arguments; it returns nothing when the command should go on, 0 after printing the help, and 2
// (after Fail) on a bad flag.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

namespace furrow::cli {

int Fail(const char* command, int code, std::string message);

std::optional<int> ParseArgs(CLI::App& app, const char* command,
                             const std::vector<std::string>& args);

}  // namespace furrow::cli
