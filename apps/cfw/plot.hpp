// Figures drawn with gnuplot: reaction force and moment magnitude against time, one panel per
// joint (the paper's Figs. 3 and 4), and the per-joint RMS as bars; from a run or an analysis, or
// re-drawn from the CSV files that `--csv DIR` writes.
#pragma once

#include <cfw/dynamics.hpp>
#include <cfw/error.hpp>
#include <cfw/io.hpp>
#include <cfw/trajectory.hpp>
#include <string>
#include <utility>
#include <vector>

namespace cfw::plot {

// gnuplot not found, failing or writing no usable figure, or the figures cannot be put in place.
class PlotError : public Error {
 public:
  explicit PlotError(const std::string& message) : Error(message) {}
};

// One set of curves, e.g. "original" or "optimized": samples x joints magnitudes, the force and
// the moment in the figure's moment mode (`constraint` drops the actuated component, as Table 2).
struct Series {
  std::string label;
  Matrix force, moment;
};

struct Data {
  Vector time;
  MomentMode mode = MomentMode::full;
  std::vector<Series> series;

  Index joint_count() const { return series.empty() ? 0 : series.front().force.cols(); }
};

Series series(const std::string& label, const ReactionHistory& history, MomentMode mode);

// DIR/original.csv and DIR/optimized.csv (cfw run --csv), else DIR/reactions.csv (cfw analyze
// --csv). Throws InputError naming the file, line and column of anything malformed.
Data read_csv_directory(const std::string& directory, MomentMode mode);

struct Options {
  std::string directory;
  bool png = true, svg = true;
  int width = 1200, height = 800;  // pixels, both formats
};

// "png", "svg" or "both"; "WIDTHxHEIGHT". Throw InputError naming `flag`.
void set_format(Options& options, const std::string& format, const char* flag);
void set_size(Options& options, const std::string& size, const char* flag);

// A gnuplot single-quoted string holding `text`.
std::string quote(const std::string& text);

// gnuplot's absolute path, searched on PATH as execvp does; PlotError when there is none.
std::string find_gnuplot();

// The figures of run, analyze and plot: force, moment and rms.
inline const std::vector<std::string> kReactionFigures{"force", "moment", "rms"};

// The figure file names of `stems` in the requested formats (force.png, ...), and their paths in
// options.directory; declare_figures adds those paths to `outputs` (their directory created).
std::vector<std::string> figure_names(const Options& options, const std::vector<std::string>& stems);
std::vector<std::string> figure_paths(const Options& options, const std::vector<std::string>& stems);
void declare_figures(OutputTransaction& outputs, const Options& options, const std::vector<std::string>& stems,
                     const std::string& what);

// Figures of one's own drawn the same way (cfw bench's performance profiles): data files written
// beside the script, and per figure its name (no extension) and the gnuplot commands that draw it
// once the terminal and output are set (once per requested format).
struct Drawing {
  std::vector<std::pair<std::string, std::string>> files;    // file name, contents
  std::vector<std::pair<std::string, std::string>> figures;  // name, gnuplot commands
};

// Renders every figure, once the figure directory is prepared (declare_figures, then
// OutputTransaction::prepare), in a temporary directory DIR/.cfw-plot-XXXXXX: gnuplot runs without
// a shell, on a script and data written there, its exit status, stderr and output files checked;
// the figures are kept in memory and the directory removed. write_to() hands them to the
// transaction that commits them with the command's other outputs.
class Figures {
 public:
  Figures(const Data& data, const Options& options);
  Figures(const Drawing& drawing, const Options& options);

  void write_to(OutputTransaction& outputs) const;
  // One line for the report: where the figures went.
  std::string summary() const;

 private:
  void render(const std::vector<std::pair<std::string, std::string>>& files, const Options& options,
              const std::string& gnuplot);

  std::string shown_directory_;
  std::vector<std::string> paths_, contents_;
};

}  // namespace cfw::plot
