// terrafit command-line entry point: a thin layer that parses, dispatches and maps errors to exit codes.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>

#include "command.h"
#include "terrafit/error.h"

namespace terrafit::cli {
std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}
bool register_command(std::string name, std::string description, Setup setup) {
  registry().push_back({std::move(name), std::move(description), std::move(setup)});
  return true;
}
}  // namespace terrafit::cli

int main(int argc, char** argv) {
  using namespace terrafit::cli;
  CLI::App app{"terrafit: calibrated terramechanics models from force-depth recordings of robot feet in sand"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "terrafit 0.1.0");
  std::vector<std::pair<CLI::App*, Runner>> runners;
  auto& commands = registry();
  std::sort(commands.begin(), commands.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
  for (auto& c : commands) {
    CLI::App* sub = app.add_subcommand(c.name, c.description);
    runners.emplace_back(sub, c.setup(*sub));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "terrafit: " << e.what() << "\n";
    return kExitInput;
  }
  try {
    for (auto& [sub, run] : runners)
      if (sub->parsed()) return run();
  } catch (const terrafit::InputError& e) {
    std::cerr << "terrafit: error: " << e.what() << "\n";
    return kExitInput;
  } catch (const terrafit::SolverError& e) {
    std::cerr << "terrafit: solver failed: " << e.what() << "\n";
    return kExitSolver;
  } catch (const std::exception& e) {
    std::cerr << "terrafit: failed: " << e.what() << "\n";
    return kExitSolver;
  }
  return kExitInput;
}
