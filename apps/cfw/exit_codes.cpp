#include "exit_codes.hpp"

#include "plot.hpp"

#include <cfw/error.hpp>

#include <stdexcept>

namespace cfw::cli {

int exit_code(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const PluginError&) {
    return exit_plugin_error;
  } catch (const InputError&) {
    return exit_bad_input;
  } catch (const plot::PlotError&) {
    return exit_plot_error;
  } catch (...) {
    return exit_internal_error;
  }
}

std::string error_message(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const plot::PlotError& e) {
    return e.what();  // cfw's own text, with gnuplot's stderr as its lines
  } catch (const std::exception& e) {
    return printable(e.what());
  } catch (...) {
    return "an exception not derived from std::exception";
  }
}

std::string error_line(const std::exception_ptr& error) {
  return (exit_code(error) == exit_internal_error ? "internal error: " : "error: ") + error_message(error) + "\n";
}

void throw_for_code(int code, const std::string& message) {
  switch (code) {
    case exit_plugin_error: throw PluginError(message);
    case exit_bad_input: throw InputError(message);
    case exit_plot_error: throw plot::PlotError(message);
    default: throw std::runtime_error(message);
  }
}

}  // namespace cfw::cli
