// The `furrow` command's subcommands.
//
// Contract: each Run* function receives the arguments after the subcommand word (the program
// name and the subcommand are stripped) and returns the process exit code: 0 on success,
// 2 on bad input (unreadable file, bad JSON, validation error, bad flag value) after printing
// exactly one line naming the problem on stderr, 1 on an internal failure. They never throw.
#pragma once

#include <string>
#include <vector>

namespace furrow::cli {

int RunPlan(const std::vector<std::string>& args);
int RunSimulate(const std::vector<std::string>& args);
int RunExperiment(const std::vector<std::string>& args);

}  // namespace furrow::cli
