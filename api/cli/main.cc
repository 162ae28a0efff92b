// furrow: the offline command. Dispatches `furrow plan|simulate|experiment ...`.
#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "commands.h"

namespace {

void PrintUsage(std::ostream& out) {
  out << "usage: furrow <command> [options]\n"
         "commands:\n"
         "  plan FIELD.json        plan a coverage mission for a field\n"
         "  simulate MISSION.json  drive a planned mission with the tracking engine\n"
         "  experiment             run the reproduction experiments\n"
         "Run `furrow <command> --help` for the command's options.\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    PrintUsage(std::cerr);
    return 2;
  }
  const std::string command = argv[1];
  if (command == "-h" || command == "--help" || command == "help") {
    PrintUsage(std::cout);
    return 0;
  }
  std::vector<std::string> args(argv + 2, argv + argc);
  try {
    if (command == "plan") return furrow::cli::RunPlan(args);
    if (command == "simulate") return furrow::cli::RunSimulate(args);
    if (command == "experiment") return furrow::cli::RunExperiment(args);
  } catch (const std::exception& e) {
    std::cerr << "furrow " << command << ": internal error: " << e.what() << "\n";
    return 1;
  } catch (...) {
    std::cerr << "furrow " << command << ": internal error\n";
    return 1;
  }
  std::cerr << "furrow: unknown command '" << command << "'\n";
  PrintUsage(std::cerr);
  return 2;
}
