// CSV trajectory files: time,q1..qn or time,q1..qn,qd1..qdn,qdd1..qddn, columns named by a header.
#include "trajectory_csv.hpp"

#include <cfw/error.hpp>
#include <cfw/io.hpp>
#include <cfw/spline.hpp>

#include <fmt/format.h>

#include <charconv>
#include <sstream>

namespace cfw::detail {

namespace {

// The cells of one CSV line, without surrounding blanks.
std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> cells;
  for (std::size_t begin = 0;;) {
    const auto comma = line.find(',', begin);
    std::string cell = line.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    cell.erase(0, cell.find_first_not_of(" \t"));
    cell.erase(cell.find_last_not_of(" \t") + 1);
    cells.push_back(std::move(cell));
    if (comma == std::string::npos) return cells;
    begin = comma + 1;
  }
}

std::string column_count_error(Index joints, std::size_t count) {
  return fmt::format("expected {} columns (time,q1..q{}) or {} (with velocities and accelerations), got {}", 1 + joints,
                     joints, 1 + 3 * joints, count);
}

// The header line: where each column's values go in a row laid out as time, q1..qn, qd1..qdn,
// qdd1..qddn. Names: `time` first, then q1..qn or the joint names (any order), then optionally
// qd1..qdn or qd_<joint> and qdd1..qddn or qdd_<joint>.
std::vector<Index> csv_header(const std::vector<std::string>& cells, const std::string& where, Index joints,
                              const std::vector<std::string>& joint_names) {
  if (static_cast<Index>(cells.size()) != 1 + joints && static_cast<Index>(cells.size()) != 1 + 3 * joints)
    throw InputError(fmt::format("{}: header: {}", where, column_count_error(joints, cells.size())));
  const auto slot_of = [&](const std::string& cell) -> Index {
    const char* prefixes[] = {"", "qd_", "qdd_"};
    for (Index quantity = 2; quantity >= 0; --quantity) {
      const std::string prefix = prefixes[quantity];
      for (Index j = 0; j < static_cast<Index>(joint_names.size()) && j < joints; ++j)
        if (!joint_names[j].empty() && cell == prefix + joint_names[j]) return 1 + quantity * joints + j;
    }
    const char* numbered[] = {"q", "qd", "qdd"};
    for (Index quantity = 2; quantity >= 0; --quantity) {
      const std::string prefix = numbered[quantity];
      if (cell.rfind(prefix, 0) != 0 || cell.size() == prefix.size()) continue;
      Index k = 0;
      const char* digits = cell.data() + prefix.size();
      const auto [end, error] = std::from_chars(digits, cell.data() + cell.size(), k);
      if (error == std::errc() && end == cell.data() + cell.size() && digits[0] != '0' && k >= 1 && k <= joints)
        return 1 + quantity * joints + k - 1;
    }
    return -1;
  };
  std::string named;  // the first two joint names, for the message
  for (Index j = 0; j < static_cast<Index>(joint_names.size()) && j < 2; ++j)
    if (!joint_names[j].empty()) named += joint_names[j] + ", ";
  const std::string expected = fmt::format(
      "expected time, then q1..q{0}{1}, then optionally qd1..qd{0} and qdd1..qdd{0}{2}", joints,
      named.empty() ? "" : fmt::format(" or the joint names ({}...)", named),
      named.empty() ? "" : " (or qd_<joint>, qdd_<joint>)");
  std::vector<Index> slots{0};
  std::vector<Index> column_of(1 + 3 * joints, 0);
  for (std::size_t c = 1; c < cells.size(); ++c) {
    const Index slot = slot_of(cells[c]);
    if (slot < 0 || (cells.size() == static_cast<std::size_t>(1 + joints) && slot > joints))
      throw InputError(fmt::format("{}: column {}: '{}' is not a column name: {}", where, c + 1, cells[c], expected));
    if (column_of[slot] != 0)
      throw InputError(fmt::format("{}: column {}: '{}' is the same joint and quantity as column {} ('{}')", where, c + 1,
                                   cells[c], column_of[slot] + 1, cells[column_of[slot]]));
    column_of[slot] = static_cast<Index>(c);
    slots.push_back(slot);
  }
  return slots;
}

// One data cell: a finite number, or an error naming the line and column.
double csv_number(const std::string& cell, const std::string& where, std::size_t column, bool first_line) {
  double value = 0;
  const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (ec == std::errc::result_out_of_range)
    throw InputError(fmt::format("{}: column {}: value out of the range of doubles, got '{}'", where, column, cell));
  if (ec != std::errc() || ptr != cell.data() + cell.size() || cell.empty())
    throw InputError(fmt::format("{}: column {}: expected a number, got '{}'{}", where, column, cell,
                                 first_line ? " (a header line starts with 'time')" : ""));
  if (!std::isfinite(value))
    throw InputError(fmt::format("{}: column {}: value must be finite, got '{}'", where, column, cell));
  return value;
}

}  // namespace

Trajectory read_csv_trajectory(const std::string& path, Index joints, const std::vector<std::string>& joint_names,
                               bool& with_derivatives) {
  std::istringstream in(read_text_file(path, "trajectory"));
  std::vector<std::vector<double>> rows;
  std::vector<Index> slots;  // from the header; empty: columns in the documented order
  bool first_line = true;
  std::string line;
  long line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    const std::string where = fmt::format("{}:{}", path, line_number);
    const std::vector<std::string> cells = csv_cells(line);
    if (first_line && cells[0] == "time") {
      slots = csv_header(cells, where, joints, joint_names);
      first_line = false;
      continue;
    }
    std::vector<double> values(cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c) values[c] = csv_number(cells[c], where, c + 1, first_line);
    first_line = false;
    const Index count = static_cast<Index>(values.size());
    if (!slots.empty() && count != static_cast<Index>(slots.size()))
      throw InputError(fmt::format("{}: {} columns, but the header has {}", where, count, slots.size()));
    if (count != 1 + joints && count != 1 + 3 * joints) throw InputError(where + ": " + column_count_error(joints, values.size()));
    if (!rows.empty() && count != static_cast<Index>(rows.front().size()))
      throw InputError(fmt::format("{}: {} columns, but earlier rows have {}", where, count, rows.front().size()));
    if (!rows.empty() && !(values[0] > rows.back()[0]))
      throw InputError(fmt::format("{}: time must increase strictly ({} after {})", where, values[0], rows.back()[0]));
    if (!slots.empty()) {
      std::vector<double> ordered(values.size());
      for (std::size_t c = 0; c < values.size(); ++c) ordered[slots[c]] = values[c];
      values = std::move(ordered);
    }
    rows.push_back(std::move(values));
  }
  if (rows.size() < 4) throw InputError(fmt::format("{}: needs at least 4 samples, got {}", path, rows.size()));
  const Index N = static_cast<Index>(rows.size());
  with_derivatives = static_cast<Index>(rows.front().size()) == 1 + 3 * joints;
  Trajectory trajectory;
  trajectory.source = path;
  trajectory.time.resize(N);
  trajectory.q.resize(N, joints);
  trajectory.qd.resize(N, joints);
  trajectory.qdd.resize(N, joints);
  for (Index s = 0; s < N; ++s) {
    trajectory.time[s] = rows[s][0];
    for (Index j = 0; j < joints; ++j) {
      trajectory.q(s, j) = rows[s][1 + j];
      if (with_derivatives) {
        trajectory.qd(s, j) = rows[s][1 + joints + j];
        trajectory.qdd(s, j) = rows[s][1 + 2 * joints + j];
      }
    }
  }
  return trajectory;
}

Trajectory load_csv_trajectory(const std::string& path, Index joints, const std::vector<std::string>& names) {
  bool with_derivatives = false;
  Trajectory trajectory = read_csv_trajectory(path, joints, names, with_derivatives);
  if (!with_derivatives) differentiate_by_spline(trajectory.time, trajectory.q, trajectory.qd, trajectory.qdd);
  return trajectory;
}

}  // namespace cfw::detail
