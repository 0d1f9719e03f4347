// The one mapping of errors to exit codes (README.md, "Exit codes"): cfw's main() and cfw bench,
// whose ranks and jobs carry their failures as codes, both use it.
#pragma once

#include <exception>
#include <string>

namespace cfw::cli {

enum ExitCode : int {
  exit_success = 0,
  exit_internal_error = 1,  // a bug: anything that is not one of the errors below
  exit_bad_input = 2,       // InputError (OptionError included), and command-line parse errors
  exit_plugin_error = 3,    // PluginError, and the watchdog's end of a plugin call that does not return
  exit_not_converged = 4,   // no accepted optimum, or the time limit reached
  exit_plot_error = 5,      // plot::PlotError: gnuplot not found or failed, or the figures could not be put in place
};

// The exit code of `error`.
int exit_code(const std::exception_ptr& error);

// The line cfw prints on stderr for `error` (newline included): "error: MESSAGE", or
// "internal error: MESSAGE" for exit code 1; text from plugins and files escaped with printable().
std::string error_line(const std::exception_ptr& error);

// The message of `error` alone, escaped as in error_line().
std::string error_message(const std::exception_ptr& error);

// Throws the error type that exit_code() maps to `code` with `message`: a failure that travelled as
// a code (between MPI ranks, out of a job) raised again.
[[noreturn]] void throw_for_code(int code, const std::string& message);

}  // namespace cfw::cli
