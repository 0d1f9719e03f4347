#include "plot_options.hpp"

#include "outputs.hpp"

namespace cfw::cli {

void add_plot_options(CLI::App& command, PlotOptions& plot, const std::string& help) {
  CLI::Option* directory = command.add_option("--plot", plot.directory, help)->check(outputs::non_empty_path());
  command.add_option("--plot-format", plot.format, "figure format: png, svg or both (default both)")
      ->needs(directory);
  command.add_option("--plot-size", plot.size, "figure size WIDTHxHEIGHT in pixels (default 1200x800)")
      ->needs(directory);
}

cfw::plot::Options figure_options(const std::string& directory, const PlotOptions& plot, const char* format_flag,
                                  const char* size_flag) {
  cfw::plot::Options options;
  options.directory = directory;
  cfw::plot::set_format(options, plot.format, format_flag);
  cfw::plot::set_size(options, plot.size, size_flag);
  return options;
}

std::optional<cfw::plot::Options> requested_figures(const PlotOptions& plot) {
  if (plot.directory.empty()) return std::nullopt;
  return figure_options(plot.directory, plot, "--plot-format", "--plot-size");
}

std::optional<cfw::plot::Options> drawable_figures(const PlotOptions& plot) {
  std::optional<cfw::plot::Options> options = requested_figures(plot);
  if (options) cfw::plot::find_gnuplot();
  return options;
}

}  // namespace cfw::cli
