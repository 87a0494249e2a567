#pragma once
// How `omnilivo` subcommands plug into main.cpp: each lives in its own <name>_command.cpp and
// provides an add<Name>Command(CLI::App& parent) that declares its options and returns the
// subcommand with the function that runs it (returning the process exit code). main.cpp parses,
// then runs the one subcommand that was given. To add one: write the file, declare its add
// function below, and add one line to main.cpp.

#include <cstdio>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace omnilivo::cli {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

/// Exit codes shared by the subcommands.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;  // bad input file, evaluation not possible, output not writable
// suite: a run missed its bounds, or a gated relation does not hold
constexpr int kExitThresholdsMissed = 2;

/// Prints "omnilivo <command>: error: <message>" to stderr and returns kExitFailure.
inline int reportFailure(const char* command, const std::string& message) {
  std::fprintf(stderr, "omnilivo %s: error: %s\n", command, message.c_str());
  return kExitFailure;
}

Command addEvaluateCommand(CLI::App& parent);
Command addRunCommand(CLI::App& parent);
Command addSimulateCommand(CLI::App& parent);
Command addSuiteCommand(CLI::App& parent);

}  // namespace omnilivo::cli
