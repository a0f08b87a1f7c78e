// Shared by the CLI tests: run the built `terrafit` binary (TERRAFIT_CLI) as a user does, capturing the exit
// code, stdout and stderr, and give each test process its own scratch folder.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "terrafit/io/csv.h"

namespace terrafit::test {

struct CliRun {
  int code;  // exit code, -1 if the process did not exit normally (crash)
  std::string out, err;
};

// <tmp>/terrafit_<tag>_<pid>/<name>; the folder is created.
inline std::filesystem::path scratch(const std::string& tag, const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("terrafit_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

inline CliRun run_cli(const std::string& tag, const std::string& args) {
  const std::string o = scratch(tag, "out.txt").string(), e = scratch(tag, "err.txt").string();
  const std::string cmd = std::string(TERRAFIT_CLI) + " " + args + " > " + o + " 2> " + e;
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, io::read_file(o), io::read_file(e)};
}

}  // namespace terrafit::test
