// The figure options of the commands that draw (run, analyze and bench: --plot DIR, --plot-format,
// --plot-size; cfw plot has the same as --output, --format, --size).
#pragma once

#include "plot.hpp"

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

namespace cfw::cli {

struct PlotOptions {
  std::string directory, format = "both", size = "1200x800";
};

// --plot DIR (`help` says what is drawn), and --plot-format and --plot-size, which need it.
void add_plot_options(CLI::App& command, PlotOptions& plot, const std::string& help);

// The figure options for `directory`, format and size checked (InputError naming the flags).
cfw::plot::Options figure_options(const std::string& directory, const PlotOptions& plot, const char* format_flag,
                                  const char* size_flag);
// --plot's figures (none without --plot DIR), format and size checked.
std::optional<cfw::plot::Options> requested_figures(const PlotOptions& plot);
// The same with gnuplot found, for a command that checks it before any computation (so that a
// missing gnuplot costs nothing).
std::optional<cfw::plot::Options> drawable_figures(const PlotOptions& plot);

// The --plot help of run and analyze.
inline const char* const kReactionFiguresHelp = "draw force, moment and RMS figures with gnuplot into this directory";

}  // namespace cfw::cli
