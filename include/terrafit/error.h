// terrafit error types. Library code never aborts the process: bad input throws InputError (the CLI maps it
// to exit code 2), a solver that cannot deliver a usable answer throws or reports SolverError (exit code 1).
#pragma once

#include <stdexcept>
#include <string>

namespace terrafit {

// Bad input at an API boundary: what was expected, what was found, and where (file/line/column when known).
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  InputError(const std::string& file, long line, const std::string& column, const std::string& message)
      : std::runtime_error(format(file, line, column, message)),
        file_(file), line_(line), column_(column) {}

  const std::string& file() const { return file_; }
  long line() const { return line_; }            // 1-based; 0 when not applicable
  const std::string& column() const { return column_; }

 private:
  static std::string format(const std::string& file, long line, const std::string& column,
                            const std::string& message) {
    std::string out = file.empty() ? std::string("<input>") : file;
    if (line > 0) out += ":" + std::to_string(line);
    if (!column.empty()) out += ": column '" + column + "'";
    return out + ": " + message;
  }
  std::string file_;
  long line_ = 0;
  std::string column_;
};

// A numerical method failed to give a usable result (no convergence, singular system, unstable time step).
class SolverError : public std::runtime_error {
 public:
  explicit SolverError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace terrafit
