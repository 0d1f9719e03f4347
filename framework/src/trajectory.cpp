#include "yaml_fields.hpp"

#include <cfw/io.hpp>
#include <cfw/trajectory.hpp>

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include <charconv>
#include <numbers>
#include <sstream>

namespace cfw {

void require_same_joints(const Trajectory& trajectory, const std::string& robot_source, Index robot_joints) {
  if (trajectory.joint_count() != robot_joints)
    throw InputError(fmt::format("trajectory {} has {} joints but robot {} has {}", trajectory.source,
                                 trajectory.joint_count(), robot_source, robot_joints));
}

Trajectory cycloidal_trajectory(const std::vector<CycloidalJoint>& joints, Index samples) {
  if (samples < 2) throw InputError(fmt::format("a trajectory needs at least 2 samples, got {}", samples));
  const Index n = static_cast<Index>(joints.size());
  double duration = 0;
  for (const auto& joint : joints) {
    if (!(joint.period > 0)) throw InputError(fmt::format("trajectory period must be positive, got {}", joint.period));
    duration = std::max(duration, joint.period);
  }
  Trajectory trajectory;
  trajectory.time = Vector::LinSpaced(samples, 0, duration);
  trajectory.q.resize(samples, n);
  trajectory.qd.resize(samples, n);
  trajectory.qdd.resize(samples, n);
  for (Index j = 0; j < n; ++j) {
    const double T = joints[j].period, span = joints[j].end - joints[j].start;
    const double w = 2 * std::numbers::pi / T;
    for (Index s = 0; s < samples; ++s) {
      // Joints with a shorter period rest at their end value after it.
      const double t = std::min(trajectory.time[s], T);
      const bool moving = trajectory.time[s] <= T;
      trajectory.q(s, j) = joints[j].start + span / T * (t - std::sin(w * t) / w);
      trajectory.qd(s, j) = moving ? span / T * (1 - std::cos(w * t)) : 0;
      trajectory.qdd(s, j) = moving ? span / T * w * std::sin(w * t) : 0;
    }
  }
  return trajectory;
}

Trajectory default_trajectory(Index joints) {
  Trajectory trajectory = cycloidal_trajectory(
      std::vector<CycloidalJoint>(joints, CycloidalJoint{0, std::numbers::pi, 10}), 1001);
  trajectory.source = "<built-in eq. (28): 0 -> 180 deg, T = 10 s, 1001 samples>";
  return trajectory;
}

void differentiate_by_spline(const Vector& time, const Matrix& q, Matrix& qd, Matrix& qdd) {
  const Index N = time.size();
  if (N < 4) throw InputError(fmt::format("spline differentiation needs at least 4 samples, got {}", N));
  const Vector h = time.tail(N - 1) - time.head(N - 1);
  // Second derivatives M at the samples: continuity of the first derivative at interior knots
  // and not-a-knot ends (third derivative continuous at the second and second-last knots).
  std::vector<Eigen::Triplet<double>> entries;
  entries.emplace_back(0, 0, h[1]);
  entries.emplace_back(0, 1, -(h[0] + h[1]));
  entries.emplace_back(0, 2, h[0]);
  for (Index i = 1; i < N - 1; ++i) {
    entries.emplace_back(i, i - 1, h[i - 1]);
    entries.emplace_back(i, i, 2 * (h[i - 1] + h[i]));
    entries.emplace_back(i, i + 1, h[i]);
  }
  entries.emplace_back(N - 1, N - 3, h[N - 2]);
  entries.emplace_back(N - 1, N - 2, -(h[N - 3] + h[N - 2]));
  entries.emplace_back(N - 1, N - 1, h[N - 3]);
  Eigen::SparseMatrix<double> system(N, N);
  system.setFromTriplets(entries.begin(), entries.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(system);
  if (lu.info() != Eigen::Success) throw InputError("spline differentiation: singular system (repeated times?)");

  Matrix rhs = Matrix::Zero(N, q.cols());
  for (Index i = 1; i < N - 1; ++i)
    rhs.row(i) = 6 * ((q.row(i + 1) - q.row(i)) / h[i] - (q.row(i) - q.row(i - 1)) / h[i - 1]);
  qdd = lu.solve(rhs);
  qd.resize(N, q.cols());
  for (Index i = 0; i < N - 1; ++i)
    qd.row(i) = (q.row(i + 1) - q.row(i)) / h[i] - h[i] * (2 * qdd.row(i) + qdd.row(i + 1)) / 6;
  qd.row(N - 1) = (q.row(N - 1) - q.row(N - 2)) / h[N - 2] + h[N - 2] * (qdd.row(N - 2) + 2 * qdd.row(N - 1)) / 6;
}

namespace {

Trajectory load_yaml_trajectory(const std::string& path, Index joints) {
  const yaml::Context c{path};
  const YAML::Node root = yaml::load(read_text_file(path, "trajectory"), path);
  if (!root.IsMap()) c.fail(root, "(top level)", "expected a mapping");
  yaml::check_keys(c, root, "", {"type", "angle_unit", "samples", "period", "start", "end", "joints"});
  const std::string type = yaml::text(c, yaml::required(c, root, "", "type"), "type");
  if (type != "cycloidal") c.fail(root["type"], "type", fmt::format("expected cycloidal, got '{}'", type));
  const double scale = yaml::angle_scale(c, root);
  Index samples = 1001;
  if (const YAML::Node node = root["samples"]) {
    samples = yaml::integer(c, node, "samples");
    if (samples < 2) c.fail(node, "samples", fmt::format("must be at least 2, got {}", samples));
  }
  CycloidalJoint common{scale * yaml::real_or(c, root, "", "start", 0), scale * yaml::real_or(c, root, "", "end", 180),
                        yaml::real_or(c, root, "", "period", 10)};
  if (root["period"] && !(common.period > 0)) c.fail(root["period"], "period", "must be positive");
  std::vector<CycloidalJoint> per_joint(joints, common);
  if (const YAML::Node list = root["joints"]) {
    if (!list.IsSequence() || static_cast<Index>(list.size()) != joints)
      c.fail(list, "joints", fmt::format("expected a list of {} entries (one per joint of the robot)", joints));
    for (Index j = 0; j < joints; ++j) {
      const std::string field = fmt::format("joints[{}]", j);
      const YAML::Node entry = list[j];
      yaml::check_keys(c, entry, field, {"start", "end", "period"});
      per_joint[j].start = entry["start"] ? scale * yaml::real(c, entry["start"], field + ".start") : common.start;
      per_joint[j].end = entry["end"] ? scale * yaml::real(c, entry["end"], field + ".end") : common.end;
      per_joint[j].period = yaml::real_or(c, entry, field, "period", common.period);
      if (!(per_joint[j].period > 0)) c.fail(entry, field + ".period", "must be positive");
    }
  }
  Trajectory trajectory = cycloidal_trajectory(per_joint, samples);
  trajectory.source = path;
  return trajectory;
}

Trajectory load_csv_trajectory(const std::string& path, Index joints) {
  std::istringstream in(read_text_file(path, "trajectory"));
  std::vector<std::vector<double>> rows;
  std::string line;
  long line_number = 0;
  Index columns = -1;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    std::vector<double> values;
    std::size_t begin = 0;
    bool numeric = true;
    while (true) {
      const auto comma = line.find(',', begin);
      std::string cell = line.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
      cell.erase(0, cell.find_first_not_of(" \t"));
      cell.erase(cell.find_last_not_of(" \t") + 1);
      double value = 0;
      const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
      if (ec != std::errc() || ptr != cell.data() + cell.size() || cell.empty()) {
        numeric = false;
      } else if (!std::isfinite(value)) {
        throw InputError(fmt::format("{}:{}: column {}: value must be finite, got '{}'", path, line_number,
                                     values.size() + 1, cell));
      }
      values.push_back(value);
      if (comma == std::string::npos) break;
      begin = comma + 1;
    }
    if (!numeric) {
      if (rows.empty() && columns < 0) {  // a header line
        columns = static_cast<Index>(values.size());
        continue;
      }
      throw InputError(fmt::format("{}:{}: expected numbers separated by commas", path, line_number));
    }
    const Index count = static_cast<Index>(values.size());
    if (count != 1 + joints && count != 1 + 3 * joints)
      throw InputError(fmt::format("{}:{}: expected {} columns (time,q1..q{}) or {} (with velocities and "
                                   "accelerations), got {}",
                                   path, line_number, 1 + joints, joints, 1 + 3 * joints, count));
    if (!rows.empty() && count != static_cast<Index>(rows.front().size()))
      throw InputError(fmt::format("{}:{}: {} columns, but earlier rows have {}", path, line_number, count,
                                   rows.front().size()));
    if (!rows.empty() && !(values[0] > rows.back()[0]))
      throw InputError(fmt::format("{}:{}: time must increase strictly ({} after {})", path, line_number,
                                   values[0], rows.back()[0]));
    rows.push_back(std::move(values));
  }
  if (rows.size() < 4) throw InputError(fmt::format("{}: needs at least 4 samples, got {}", path, rows.size()));
  const Index N = static_cast<Index>(rows.size());
  const bool with_derivatives = static_cast<Index>(rows.front().size()) == 1 + 3 * joints;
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
  if (!with_derivatives) differentiate_by_spline(trajectory.time, trajectory.q, trajectory.qd, trajectory.qdd);
  return trajectory;
}

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

Trajectory load_trajectory(const std::string& path, Index joints) {
  if (ends_with(path, ".csv")) return load_csv_trajectory(path, joints);
  if (ends_with(path, ".yaml") || ends_with(path, ".yml")) return load_yaml_trajectory(path, joints);
  throw InputError(fmt::format("{}: unknown trajectory format (expected .yaml, .yml or .csv)", path));
}

}  // namespace cfw
