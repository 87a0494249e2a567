// `omnilivo`: the command-line front end of the validation layer. Subcommands live in their own
// files (see command.h); this file only registers and dispatches them.

#include <cstdio>
#include <exception>
#include <vector>

#include <CLI/CLI.hpp>

#include "validation/cli/command.h"

int main(int argc, char** argv) {
  try {
    CLI::App app{"omnilivo: Omni-LIVO estimator, simulator and validation tools"};
    app.require_subcommand(1);

    std::vector<omnilivo::cli::Command> commands;
    commands.push_back(omnilivo::cli::addEvaluateCommand(app));
    commands.push_back(omnilivo::cli::addRunCommand(app));
    commands.push_back(omnilivo::cli::addSimulateCommand(app));
    commands.push_back(omnilivo::cli::addSuiteCommand(app));
    // A new subcommand adds its add*Command line here (command.h).

    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e);
    }
    for (const auto& command : commands) {
      if (command.app->parsed()) {
        return command.run();
      }
    }
    return omnilivo::cli::kExitFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "omnilivo: error: %s\n", e.what());
    return omnilivo::cli::kExitFailure;
  } catch (...) {
    std::fprintf(stderr, "omnilivo: error: unknown exception\n");
    return omnilivo::cli::kExitFailure;
  }
}
