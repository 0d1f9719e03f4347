#include "plot.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cfw/io.hpp>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

extern char** environ;

namespace cfw::plot {

namespace fs = std::filesystem;

namespace {

// gnuplot renders the default job's figures in well under a second; this only stops a hung one.
constexpr std::chrono::seconds kGnuplotTimeout{120};

// --- CSV ------------------------------------------------------------------------------------

// Per joint, the ten columns that report::reactions_csv writes after `time`.
constexpr int kColumnsPerJoint = 10;
enum Column : int { col_fx, col_fy, col_fz, col_nx, col_ny, col_nz, col_f, col_n, col_n_constraint, col_drive };

std::string column_name(Index column) {
  if (column == 0) return "time";
  static const char* const pattern[kColumnsPerJoint] = {"f{}_x", "f{}_y", "f{}_z", "n{}_x",          "n{}_y",
                                                        "n{}_z", "f{}",   "n{}",   "n{}_constraint", "drive{}"};
  return fmt::format(fmt::runtime(pattern[(column - 1) % kColumnsPerJoint]), (column - 1) / kColumnsPerJoint + 1);
}

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  return text.substr(first, text.find_last_not_of(" \t\r\n") - first + 1);
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  for (std::size_t start = 0;;) {
    const auto comma = line.find(',', start);
    fields.push_back(
        trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

struct CsvTable {
  std::string path;
  Index joints = 0;
  std::vector<int> lines;                 // file line of each sample
  std::vector<std::vector<double>> rows;  // [sample][column]

  double at(Index sample, Index joint, Column column) const {
    return rows[sample][1 + joint * kColumnsPerJoint + column];
  }
};

CsvTable read_reactions_csv(const std::string& path) {
  const std::string text = read_text_file(path, "CSV");
  CsvTable table;
  table.path = path;
  std::size_t columns = 0;
  int line_number = 0;
  for (std::size_t start = 0; start < text.size();) {
    const auto end = std::min(text.find('\n', start), text.size());
    const std::string_view line = trim(std::string_view(text).substr(start, end - start));
    start = end + 1;
    ++line_number;
    if (line.empty()) continue;
    const std::vector<std::string_view> fields = split(line);
    const auto where = [&](std::size_t column) {
      return fmt::format("{}:{}: column {} ({})", path, line_number, column + 1, column_name(column));
    };
    if (columns == 0) {  // the header
      if (fields.size() < 1 + kColumnsPerJoint || (fields.size() - 1) % kColumnsPerJoint != 0)
        throw InputError(
            fmt::format("{}:{}: expected a header of 1 + {} columns per joint (time, then f1_x, f1_y, "
                        "f1_z, n1_x, n1_y, n1_z, f1, n1, n1_constraint, drive1, ...), got {} columns",
                        path, line_number, kColumnsPerJoint, fields.size()));
      for (std::size_t c = 0; c < fields.size(); ++c)
        if (fields[c] != column_name(c))
          throw InputError(fmt::format("{}: expected '{}', got '{}' (a CSV written by cfw run/analyze --csv)", where(c),
                                       column_name(c), fields[c]));
      columns = fields.size();
      table.joints = static_cast<Index>((columns - 1) / kColumnsPerJoint);
      continue;
    }
    if (fields.size() != columns)
      throw InputError(fmt::format("{}:{}: expected {} columns, like the header, got {}", path, line_number, columns,
                                   fields.size()));
    std::vector<double> row(columns);
    for (std::size_t c = 0; c < columns; ++c) {
      const std::string_view field = fields[c];
      const auto [end_of_number, error] = std::from_chars(field.data(), field.data() + field.size(), row[c]);
      if (field.empty() || error != std::errc() || end_of_number != field.data() + field.size())
        throw InputError(fmt::format("{}: not a number: '{}'", where(c), field));
      if (!std::isfinite(row[c])) throw InputError(fmt::format("{}: value must be finite, got '{}'", where(c), field));
      const int kind = c == 0 ? -1 : static_cast<int>((c - 1) % kColumnsPerJoint);
      if ((kind == col_f || kind == col_n || kind == col_n_constraint) && row[c] < 0)
        throw InputError(fmt::format("{}: a magnitude must not be negative, got {}", where(c), field));
    }
    if (!table.rows.empty() && !(row[0] > table.rows.back()[0]))
      throw InputError(
          fmt::format("{}: time must increase strictly ({:g} after {:g})", where(0), row[0], table.rows.back()[0]));
    table.rows.push_back(std::move(row));
    table.lines.push_back(line_number);
  }
  if (columns == 0) throw InputError(fmt::format("{}: empty file: expected the header time,f1_x,...", path));
  if (table.rows.size() < 2)
    throw InputError(fmt::format("{}: expected at least 2 samples to plot, got {}", path, table.rows.size()));
  return table;
}

// The joint type is not in the CSV, but its drive column is the moment about the axis (revolute)
// or the force along it (prismatic), written from the same double: equality identifies it. When
// both hold at every sample (drive = f_z = n_z) the constraint moment tells them apart; if that
// agrees too, both readings give the same constraint force.
bool prismatic(const CsvTable& table, Index joint) {
  bool drive_is_fz = true, drive_is_nz = true, moment_unchanged = true;
  for (Index s = 0; s < static_cast<Index>(table.rows.size()); ++s) {
    drive_is_fz = drive_is_fz && table.at(s, joint, col_drive) == table.at(s, joint, col_fz);
    drive_is_nz = drive_is_nz && table.at(s, joint, col_drive) == table.at(s, joint, col_nz);
    moment_unchanged = moment_unchanged && table.at(s, joint, col_n_constraint) == table.at(s, joint, col_n);
  }
  return drive_is_fz && (!drive_is_nz || moment_unchanged);
}

Series csv_series(const std::string& label, const CsvTable& table, MomentMode mode) {
  const Index N = static_cast<Index>(table.rows.size()), n = table.joints;
  Series result{label, Matrix(N, n), Matrix(N, n)};
  for (Index j = 0; j < n; ++j) {
    const bool drop_axial_force = mode == MomentMode::constraint && prismatic(table, j);
    for (Index s = 0; s < N; ++s) {
      // As wrench_rows() and reaction_history(): the same sum of squares, in the same order.
      double sum = 0;
      for (const Column c : {col_fx, col_fy}) sum += table.at(s, j, c) * table.at(s, j, c);
      result.force(s, j) = drop_axial_force ? std::sqrt(sum) : table.at(s, j, col_f);
      result.moment(s, j) = table.at(s, j, mode == MomentMode::full ? col_n : col_n_constraint);
    }
  }
  return result;
}

// --- gnuplot script -------------------------------------------------------------------------

}  // namespace

// Nothing is special in a single-quoted gnuplot string but the quote, written twice. (A figure
// title is double-quoted, to end in "\n": the empty line keeps the legends below it.)
std::string quote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

namespace {

const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
const char* colour(std::size_t series) { return kColours[series % std::size(kColours)]; }

Vector rms(const Matrix& m) { return m.array().square().colwise().mean().sqrt().transpose(); }

// time, then every series' force per joint, then every series' moment per joint.
std::string curves_data(const Data& data) {
  std::string out = "# time";
  for (const char* quantity : {"force", "moment"})
    for (const Series& s : data.series)
      for (Index j = 1; j <= data.joint_count(); ++j) out += fmt::format(" {}_{}_{}", quantity, s.label, j);
  out += "\n";
  for (Index t = 0; t < data.time.size(); ++t) {
    out += fmt::format("{:.17g}", data.time[t]);
    for (const bool force : {true, false})
      for (const Series& s : data.series)
        for (Index j = 0; j < data.joint_count(); ++j)
          out += fmt::format(" {:.17g}", (force ? s.force : s.moment)(t, j));
    out += "\n";
  }
  return out;
}

// joint, every series' RMS, then each as a bar label.
std::string rms_data(const Data& data, bool force) {
  std::vector<Vector> values;
  for (const Series& s : data.series) values.push_back(rms(force ? s.force : s.moment));
  std::string out;
  for (Index j = 0; j < data.joint_count(); ++j) {
    out += fmt::format("{}", j + 1);
    for (const Vector& v : values) out += fmt::format(" {:.17g}", v[j]);
    for (const Vector& v : values) out += fmt::format(" \"{:#.4g}\"", v[j]);
    out += "\n";
  }
  return out;
}

struct Layout {
  Index rows, columns;
};
Layout grid(Index panels) {
  const Index columns = std::max<Index>(1, static_cast<Index>(std::ceil(std::sqrt(static_cast<double>(panels)))));
  return {(panels + columns - 1) / columns, columns};
}

std::string curves_figure(const Data& data, bool force) {
  const Index n = data.joint_count(), S = static_cast<Index>(data.series.size());
  const Layout layout = grid(n);
  const bool full = data.mode == MomentMode::full;
  const std::string title =
      force ? fmt::format("Reaction force magnitude |f| at each joint{}",
                          full ? "" : " (constraint part: the force along a prismatic axis left out)")
            : fmt::format("Reaction moment magnitude |n| at each joint ({})",
                          full ? "full: the drive torque about a revolute axis included"
                               : "constraint part: the moment about a revolute axis left out");
  std::string out = fmt::format("set multiplot layout {},{} rowsfirst title \"{}\\n\" font ',13'\n", layout.rows,
                                layout.columns, title);
  // Moments from zero (the optimized ones are near it); forces autoscaled, or their change is invisible.
  out += fmt::format("set grid\nset autoscale xfixmin\nset autoscale xfixmax\n{}\n",
                     force ? "set autoscale y" : "set yrange [0:*]");
  out += "set key outside top center horizontal samplen 3 width 1\n";
  out += fmt::format("set xlabel 'time (s)'\nset ylabel {}\n", quote(force ? "|f| (N)" : "|n| (N m)"));
  for (Index j = 0; j < n; ++j) {
    out += fmt::format("set title 'joint {}'\nplot ", j + 1);
    for (Index s = 0; s < S; ++s) {
      const Index column = 2 + (force ? 0 : S * n) + s * n + j;
      out += fmt::format("{}'curves.dat' using 1:{} with lines lw 1.6 dt {} lc rgb '{}' title {}", s ? ", " : "",
                         column, s == 0 ? 1 : 2, colour(s), quote(data.series[s].label));
    }
    out += "\n";
  }
  return out + "unset multiplot\n";
}

std::string rms_figure(const Data& data) {
  const Index n = data.joint_count(), S = static_cast<Index>(data.series.size());
  const double width = 0.8 / static_cast<double>(S);
  std::string out = fmt::format("set multiplot layout 1,2 title \"{}\\n\" font ',13'\n",
                                (fmt::format("RMS reaction at each joint over the trajectory (moment: {})",
                                             data.mode == MomentMode::full ? "full" : "constraint part")));
  out += fmt::format("set style fill solid 0.85 border -1\nset boxwidth {:.6g}\nset grid ytics\n", width * 0.95);
  out += fmt::format("set xrange [0.4:{:.6g}]\nset xtics 1\nset xlabel 'joint'\n", static_cast<double>(n) + 0.6);
  out += "set key outside top center horizontal samplen 2 width 1\n";
  for (const bool force : {true, false}) {
    double top = 0;
    for (const Series& s : data.series) top = std::max(top, rms(force ? s.force : s.moment).maxCoeff());
    out += fmt::format("set title {}\nset ylabel {}\nset yrange [0:{:.6g}]\nplot ", quote(force ? "force" : "moment"),
                       quote(force ? "RMS |f| (N)" : "RMS |n| (N m)"), top > 0 ? 1.15 * top : 1.0);
    const char* file = force ? "'rms_force.dat'" : "'rms_moment.dat'";
    for (Index s = 0; s < S; ++s) {
      const double offset = (static_cast<double>(s) - static_cast<double>(S - 1) / 2) * width;
      out += fmt::format("{}{} using ($1{:+.6g}):{} with boxes lc rgb '{}' title {}, ", s ? ", " : "", file, offset,
                         2 + s, colour(s), quote(data.series[s].label));
      out += fmt::format("{} using ($1{:+.6g}):{}:{} with labels rotate by 90 left offset 0,0.4 font ',8' notitle",
                         file, offset, 2 + s, 2 + S + s);
    }
    out += "\n";
  }
  return out + "unset multiplot\n";
}

// Every figure once per requested format: the terminal, the output file, then its commands.
std::string script(const std::string& header, const std::vector<std::pair<std::string, std::string>>& figure,
                   const Options& options) {
  std::string out = header;
  const auto figures = [&](const std::string& terminal, const char* extension) {
    for (const auto& [name, commands] : figure)
      out += fmt::format("reset\n{}\nset output '{}.{}'\n{}unset output\n", terminal, name, extension, commands);
  };
  if (options.png)
    figures(fmt::format("set terminal pngcairo size {},{} noenhanced font 'sans,10' background rgb 'white'",
                        options.width, options.height),
            "png");
  if (options.svg)
    figures(fmt::format("set terminal svg size {},{} fixed noenhanced font 'sans,10' background rgb 'white'",
                        options.width, options.height),
            "svg");
  return out;
}

std::string script(const Data& data, const Options& options) {
  return script("# written by cfw; run in the directory holding curves.dat and rms_*.dat\n",
                {{"force", curves_figure(data, true)}, {"moment", curves_figure(data, false)}, {"rms", rms_figure(data)}},
                options);
}

// --- running gnuplot ------------------------------------------------------------------------

std::string last_lines(const std::string& text, std::size_t count) {
  const std::string trimmed(trim(text));
  std::size_t start = trimmed.size();
  for (std::size_t lines = 0; lines < count; ++lines) {
    start = start == 0 ? std::string::npos : trimmed.rfind('\n', start - 1);
    if (start == std::string::npos) return trimmed;
  }
  return "...\n" + trimmed.substr(start + 1);
}

std::string indent(const std::string& text) {
  std::string out = "  ";
  for (const char c : text) out += c == '\n' ? std::string("\n  ") : std::string(1, c);
  return out;
}

// Runs `gnuplot script` in `directory` (absolute) without a shell: stdin /dev/null, stdout and
// stderr into `log`. Throws PlotError unless it exits with status 0.
void run_gnuplot(const std::string& gnuplot, const std::string& directory, const std::string& script_name,
                 const std::string& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, directory.c_str());
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::string arg0 = "gnuplot", arg1 = script_name;
  char* argv[] = {arg0.data(), arg1.data(), nullptr};
  // cfw blocks SIGINT and SIGTERM for its signal thread (handle_termination_signals); gnuplot gets
  // them unblocked, and is registered so that a signal to cfw ends it too.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t no_signals;
  sigemptyset(&no_signals);
  posix_spawnattr_setsigmask(&attributes, &no_signals);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, gnuplot.c_str(), &actions, &attributes, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  if (spawned != 0) throw PlotError(fmt::format("cannot run gnuplot ({}): {}", gnuplot, std::strerror(spawned)));
  register_child(pid);

  const auto deadline = std::chrono::steady_clock::now() + kGnuplotTimeout;
  int status = 0;
  for (;;) {
    const pid_t waited = ::waitpid(pid, &status, WNOHANG);
    if (waited == pid) break;
    if (waited < 0 && errno != EINTR) {
      const int failure = errno;
      forget_child(pid);
      throw PlotError(fmt::format("cannot wait for gnuplot ({}): {}", gnuplot, std::strerror(failure)));
    }
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      forget_child(pid);
      throw PlotError(
          fmt::format("gnuplot ({}) did not finish within {} s and was killed", gnuplot, kGnuplotTimeout.count()));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  forget_child(pid);
  std::string messages;
  try {
    messages = read_text_file(log, "gnuplot log");
  } catch (const Error&) {
  }
  const std::string shown = trim(messages).empty() ? "  (no message)" : indent(last_lines(messages, 30));
  if (WIFSIGNALED(status))
    throw PlotError(fmt::format("gnuplot ({}) was killed by signal {} ({}):\n{}", gnuplot, WTERMSIG(status),
                                strsignal(WTERMSIG(status)), shown));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw PlotError(fmt::format("gnuplot ({}) failed with exit status {}:\n{}", gnuplot,
                                WIFEXITED(status) ? WEXITSTATUS(status) : -1, shown));
  // Exit status 0: the figures were drawn; what gnuplot said is passed on, and the files checked.
  if (!trim(messages).empty())
    std::fprintf(stderr, "warning: gnuplot said:\n%s\n", indent(last_lines(messages, 30)).c_str());
}

std::uint32_t big_endian(const unsigned char* bytes) {
  return std::uint32_t{bytes[0]} << 24 | std::uint32_t{bytes[1]} << 16 | std::uint32_t{bytes[2]} << 8 | bytes[3];
}

// The value of name="value" in an XML start tag, "" when absent.
std::string attribute(const std::string& tag, const std::string& name) {
  for (auto at = tag.find(name + "=\""); at != std::string::npos; at = tag.find(name + "=\"", at + 1))
    if (at > 0 && std::isspace(static_cast<unsigned char>(tag[at - 1]))) {
      const auto start = at + name.size() + 2;
      return tag.substr(start, tag.find('"', start) - start);
    }
  return "";
}

// The figure at `path`; throws PlotError unless it is a whole PNG / SVG of the requested size.
std::string checked_figure(const fs::path& path, const Options& options) {
  const std::string name = path.filename().string();
  std::error_code error;
  if (!fs::is_regular_file(path, error) || fs::file_size(path, error) == 0)
    throw PlotError(fmt::format("gnuplot exited with status 0 but did not write {}", name));
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  if (path.extension() == ".png") {
    static const unsigned char signature[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
    if (text.size() < 33 || std::memcmp(bytes, signature, 8) != 0 || text.compare(12, 4, "IHDR") != 0 ||
        text.compare(text.size() - 8, 4, "IEND") != 0)
      throw PlotError(fmt::format("gnuplot wrote {}, but it is not a whole PNG file", name));
    if (big_endian(bytes + 16) != static_cast<std::uint32_t>(options.width) ||
        big_endian(bytes + 20) != static_cast<std::uint32_t>(options.height))
      throw PlotError(fmt::format("gnuplot wrote {} at {}x{} pixels, not the requested {}x{}", name,
                                  big_endian(bytes + 16), big_endian(bytes + 20), options.width, options.height));
  } else {
    const auto root = text.find("<svg");
    const auto root_end = text.find('>', root);
    const auto trimmed = trim(text);
    if (root == std::string::npos || root_end == std::string::npos || trimmed.size() < 6 ||
        trimmed.substr(trimmed.size() - 6) != "</svg>")
      throw PlotError(fmt::format("gnuplot wrote {}, but it is not a whole SVG document", name));
    const std::string tag = text.substr(root, root_end - root);
    if (attribute(tag, "width") != std::to_string(options.width) ||
        attribute(tag, "height") != std::to_string(options.height))
      throw PlotError(fmt::format("gnuplot wrote {} with another size than the requested {}x{}", name, options.width,
                                  options.height));
  }
  return text;
}

int parse_pixels(std::string_view text, const std::string& whole, const char* flag) {
  int value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc() || end != text.data() + text.size() || value < 64 || value > 10000)
    throw InputError(
        fmt::format("{}: '{}' is not WIDTHxHEIGHT in pixels, each 64 to 10000 (e.g. 1200x800)", flag, whole));
  return value;
}

}  // namespace

Series series(const std::string& label, const ReactionHistory& history, MomentMode mode) {
  const bool full = mode == MomentMode::full;
  return {label, full ? history.force : history.force_constraint, full ? history.moment : history.moment_constraint};
}

Data read_csv_directory(const std::string& directory, MomentMode mode) {
  std::error_code error;
  if (!fs::is_directory(directory, error))
    throw InputError(fmt::format("{}: no such directory (expected the DIR of cfw run/analyze --csv DIR)", directory));
  const fs::path dir(directory);
  const bool original = fs::exists(dir / "original.csv", error), optimized = fs::exists(dir / "optimized.csv", error);
  std::vector<std::pair<std::string, CsvTable>> tables;
  if (original || optimized) {
    if (!original || !optimized)
      throw InputError(fmt::format("{}: missing; {} is there, and a run writes both (cfw run --csv)",
                                   (dir / (original ? "optimized.csv" : "original.csv")).string(),
                                   original ? "original.csv" : "optimized.csv"));
    tables.emplace_back("original", read_reactions_csv((dir / "original.csv").string()));
    tables.emplace_back("optimized", read_reactions_csv((dir / "optimized.csv").string()));
  } else if (fs::exists(dir / "reactions.csv", error)) {
    tables.emplace_back("original", read_reactions_csv((dir / "reactions.csv").string()));
  } else {
    throw InputError(
        fmt::format("{}: no CSV to plot: expected original.csv and optimized.csv (cfw run --csv) or "
                    "reactions.csv (cfw analyze --csv)",
                    directory));
  }
  const CsvTable& first = tables.front().second;
  for (const auto& [label, table] : tables) {
    if (table.joints != first.joints)
      throw InputError(
          fmt::format("{}:1: {} joints, but {} has {}", table.path, table.joints, first.path, first.joints));
    if (table.rows.size() != first.rows.size())
      throw InputError(
          fmt::format("{}: {} samples, but {} has {}", table.path, table.rows.size(), first.path, first.rows.size()));
    for (std::size_t s = 0; s < table.rows.size(); ++s)
      if (table.rows[s][0] != first.rows[s][0])
        throw InputError(
            fmt::format("{}:{}: column 1 (time): {:.17g} differs from {}:{}: {:.17g} (not the same "
                        "trajectory)",
                        table.path, table.lines[s], table.rows[s][0], first.path, first.lines[s], first.rows[s][0]));
  }
  Data data;
  data.mode = mode;
  data.time.resize(static_cast<Index>(first.rows.size()));
  for (std::size_t s = 0; s < first.rows.size(); ++s) data.time[static_cast<Index>(s)] = first.rows[s][0];
  for (const auto& [label, table] : tables) data.series.push_back(csv_series(label, table, mode));
  return data;
}

void set_format(Options& options, const std::string& format, const char* flag) {
  if (format != "png" && format != "svg" && format != "both")
    throw InputError(fmt::format("{}: '{}' is not png, svg or both", flag, format));
  options.png = format != "svg";
  options.svg = format != "png";
}

void set_size(Options& options, const std::string& size, const char* flag) {
  const auto x = size.find('x');
  if (x == std::string::npos)
    throw InputError(
        fmt::format("{}: '{}' is not WIDTHxHEIGHT in pixels, each 64 to 10000 (e.g. 1200x800)", flag, size));
  options.width = parse_pixels(std::string_view(size).substr(0, x), size, flag);
  options.height = parse_pixels(std::string_view(size).substr(x + 1), size, flag);
}

std::string find_gnuplot() {
  const char* path = std::getenv("PATH");
  std::string search;
  if (path != nullptr) {
    search = path;
  } else {  // as execvp: the system's default path
    search.resize(::confstr(_CS_PATH, nullptr, 0));
    ::confstr(_CS_PATH, search.data(), search.size());
    search.resize(std::strlen(search.c_str()));
  }
  for (std::size_t start = 0;;) {
    const auto colon = search.find(':', start);
    const std::string dir = search.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    const std::string candidate =
        (fs::path(dir.empty() ? std::string_view(".") : std::string_view(dir)) / "gnuplot").string();
    struct stat info {};
    if (::stat(candidate.c_str(), &info) == 0 && S_ISREG(info.st_mode) && ::access(candidate.c_str(), X_OK) == 0)
      return fs::absolute(candidate).string();
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  throw PlotError(
      fmt::format("gnuplot not found: no executable 'gnuplot' in PATH ({}); install it (Debian: apt-get "
                  "install gnuplot-nox) or put it on PATH",
                  search.empty() ? "empty" : search));
}

std::vector<std::string> figure_names(const Options& options, const std::vector<std::string>& stems) {
  std::vector<std::string> names;
  for (const char* extension : {"png", "svg"}) {
    if ((extension[0] == 'p' && !options.png) || (extension[0] == 's' && !options.svg)) continue;
    for (const std::string& stem : stems) names.push_back(fmt::format("{}.{}", stem, extension));
  }
  return names;
}

std::vector<std::string> figure_paths(const Options& options, const std::vector<std::string>& stems) {
  std::vector<std::string> paths;
  for (const std::string& name : figure_names(options, stems))
    paths.push_back((fs::path(options.directory) / name).string());
  return paths;
}

void declare_figures(OutputTransaction& outputs, const Options& options, const std::vector<std::string>& stems,
                     const std::string& what) {
  for (const std::string& path : figure_paths(options, stems)) outputs.add_output(path, what, true);
}

Figures::Figures(const Data& data, const Options& options)
    : shown_directory_(options.directory), paths_(figure_paths(options, kReactionFigures)) {
  const std::string gnuplot = find_gnuplot();
  if (data.series.empty() || data.joint_count() == 0 || data.time.size() < 2)
    throw Error("internal error: nothing to plot");
  render({{"curves.dat", curves_data(data)},
          {"rms_force.dat", rms_data(data, true)},
          {"rms_moment.dat", rms_data(data, false)},
          {"figures.gp", script(data, options)}},
         options, gnuplot);
}

Figures::Figures(const Drawing& drawing, const Options& options) : shown_directory_(options.directory) {
  const std::string gnuplot = find_gnuplot();
  if (drawing.figures.empty()) throw Error("internal error: nothing to plot");
  std::vector<std::string> stems;
  for (const auto& figure : drawing.figures) stems.push_back(figure.first);
  paths_ = figure_paths(options, stems);
  std::vector<std::pair<std::string, std::string>> files = drawing.files;
  files.emplace_back("figures.gp", script("# written by cfw\n", drawing.figures, options));
  render(files, options, gnuplot);
}

// In a temporary directory inside the figure directory (prepared by the OutputTransaction), removed
// before this returns or throws, and by a signal meanwhile (with gnuplot ended).
void Figures::render(const std::vector<std::pair<std::string, std::string>>& files, const Options& options,
                     const std::string& gnuplot) {
  std::error_code error;
  fs::path directory = fs::absolute(options.directory, error).lexically_normal();
  if (!directory.has_filename()) directory = directory.parent_path();  // "fig/"
  std::string pattern = (directory / ".cfw-plot-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr)
    throw PlotError(fmt::format("{}: cannot create a temporary directory for the figures: {}", options.directory,
                                std::strerror(errno)));
  register_temporary(pattern, TemporaryKind::tree);
  struct Removed {
    std::string path;
    ~Removed() {
      std::error_code ignored;
      fs::remove_all(path, ignored);
      forget_temporary(path);
    }
  } removed{pattern};
  const fs::path temporary(pattern);
  try {
    OutputTransaction script_files;  // private to this directory (mode 0700)
    for (const auto& [name, contents] : files) script_files.add_output((temporary / name).string(), name);
    script_files.prepare();
    for (const auto& [name, contents] : files) script_files.write((temporary / name).string(), contents);
    script_files.commit();
  } catch (const InputError& e) {
    throw PlotError(e.what());
  }
  run_gnuplot(gnuplot, pattern, "figures.gp", (temporary / "gnuplot.log").string());
  for (const std::string& path : paths_) {
    const fs::path drawn = temporary / fs::path(path).filename();
    contents_.push_back(checked_figure(drawn, options));
  }
}

void Figures::write_to(OutputTransaction& outputs) const {
  for (std::size_t i = 0; i < paths_.size(); ++i) outputs.write(paths_[i], contents_[i]);
}

std::string Figures::summary() const {
  std::string list;
  for (const auto& path : paths_) list += (list.empty() ? "" : ", ") + fs::path(path).filename().string();
  return fmt::format("figures     {} in {}\n", list, shown_directory_);
}

}  // namespace cfw::plot
