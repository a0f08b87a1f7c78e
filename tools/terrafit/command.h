// Sub-command registry for the terrafit CLI. Each cmd_*.cpp registers one sub-command: it declares its
// options on the CLI11 sub-app and returns the function that runs it. The CLI only parses, calls the library
// and prints; exit codes: 0 ok, 1 solver failed / result not usable, 2 bad input.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace terrafit::cli {

using Runner = std::function<int()>;
using Setup = std::function<Runner(CLI::App& sub)>;

struct Command {
  std::string name;
  std::string description;
  Setup setup;
};

std::vector<Command>& registry();
bool register_command(std::string name, std::string description, Setup setup);

// Option check: a finite number > 0 ("expected a positive number, found '-3'"). Not CLI::PositiveNumber: that
// Range lets NaN through and words its error as a range, not as what was expected and found.
inline const CLI::Validator kPositive(
    [](std::string& v) -> std::string {
      double x = 0.0;
      std::size_t used = 0;
      try {
        x = std::stod(v, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != v.size() || !(x > 0) || !std::isfinite(x)) return "expected a positive number, found '" + v + "'";
      return "";
    },
    "POSITIVE");

// Exit codes.
inline constexpr int kExitOk = 0;
inline constexpr int kExitSolver = 1;
inline constexpr int kExitInput = 2;

}  // namespace terrafit::cli
