// cfw: reaction wrenches of serial manipulators and the mass redistribution that minimises them.
// The commands live in cfw_cli_lib (commands.hpp); this file parses and maps errors to exit codes.
#include "commands.hpp"
#include "exit_codes.hpp"

#include <cfw/io.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  cfw::handle_termination_signals();  // before any thread starts
  // Whole lines on stdout before each message on stderr, in a pipe as at a terminal (a report longer
  // than stdio's buffer was otherwise cut by the error line that follows it).
  std::setvbuf(stdout, nullptr, _IOLBF, BUFSIZ);
  CLI::App app{"cfw: joint reaction forces of serial manipulators, and link mass designs that minimise them"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "cfw 0.1.0");
  cfw::cli::Arguments arguments;
  const cfw::cli::Commands commands = cfw::cli::add_commands(app, arguments);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? cfw::cli::exit_success : cfw::cli::exit_bad_input;
  }
  try {
    return cfw::cli::run_chosen(app, commands, arguments);
  } catch (...) {
    const std::exception_ptr error = std::current_exception();
    std::fputs(cfw::cli::error_line(error).c_str(), stderr);
    return cfw::cli::exit_code(error);
  }
}
