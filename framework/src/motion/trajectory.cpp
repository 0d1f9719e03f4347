#include "memory.hpp"

#include <cfw/error.hpp>
#include <cfw/io.hpp>
#include <cfw/trajectory.hpp>
#include <cfw/yaml.hpp>

#include <Eigen/SparseCore>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <string_view>

namespace cfw {

void require_same_joints(const Trajectory& trajectory, const std::string& robot_source, Index robot_joints) {
  if (trajectory.joint_count() != robot_joints)
    throw InputError(fmt::format("trajectory {} has {} joints but robot {} has {}", trajectory.source,
                                 trajectory.joint_count(), robot_source, robot_joints));
}

namespace {

// The interval of time in which a joint moves.
struct Span {
  double begin, end;
};

// Samples every joint uniformly over [0, latest end]; motion(j, t) gives joint j's position,
// velocity and acceleration at a t inside its span. Outside its span a joint rests where the
// span leaves it, so its velocity and acceleration there are zero.
template <class Motion>
Trajectory sample_joints(const std::vector<Span>& spans, Index samples, const Motion& motion) {
  if (samples < 2) throw InputError(fmt::format("a trajectory needs at least 2 samples, got {}", samples));
  const Index n = static_cast<Index>(spans.size());
  double duration = 0;
  for (const Span& span : spans) duration = std::max(duration, span.end);
  Trajectory trajectory;
  trajectory.time = Vector::LinSpaced(samples, 0, duration);
  trajectory.q.resize(samples, n);
  trajectory.qd.resize(samples, n);
  trajectory.qdd.resize(samples, n);
  for (Index j = 0; j < n; ++j) {
    for (Index s = 0; s < samples; ++s) {
      const double t = trajectory.time[s];
      const bool moving = spans[j].begin <= t && t <= spans[j].end;
      const Vector3 state = motion(j, std::clamp(t, spans[j].begin, spans[j].end));
      trajectory.q(s, j) = state[0];
      trajectory.qd(s, j) = moving ? state[1] : 0;
      trajectory.qdd(s, j) = moving ? state[2] : 0;
    }
  }
  return trajectory;
}

// d^m/ds^m s^i at s = 1: i (i-1) ... (i-m+1).
double falling_factorial(int i, int m) {
  double product = 1;
  for (int k = 0; k < m; ++k) product *= i - k;
  return product;
}

// The via path of one joint: on segment k, q = sum_i c[6k+i] s^i with s = (t - times[k]) / h_k
// (the local variable keeps the system well scaled whatever the segment durations).
class QuinticSpline {
 public:
  explicit QuinticSpline(const ViaJoint& via) : times_(via.times) {
    const Index n = static_cast<Index>(times_.size()) - 1;  // segments
    const auto h = [&](Index k) { return times_[k + 1] - times_[k]; };
    std::vector<Eigen::Triplet<double>> entries;
    Vector rhs = Vector::Zero(6 * n);
    Index row = 0;
    for (Index k = 0; k < n; ++k) {  // each segment starts and ends at its vias
      entries.emplace_back(row, 6 * k, 1);
      rhs[row++] = via.positions[k];
      for (int i = 0; i < 6; ++i) entries.emplace_back(row, 6 * k + i, 1);
      rhs[row++] = via.positions[k + 1];
    }
    // Derivatives 1 to 4 continuous at the inner vias (each row is the condition on the m-th
    // time derivative times h_{k-1}^m).
    for (Index k = 1; k < n; ++k) {
      for (int m = 1; m <= 4; ++m, ++row) {
        for (int i = m; i < 6; ++i) entries.emplace_back(row, 6 * (k - 1) + i, falling_factorial(i, m));
        entries.emplace_back(row, 6 * k + m, -std::pow(h(k - 1) / h(k), m) * falling_factorial(m, m));
      }
    }
    // At rest at both ends: zero velocity and acceleration.
    for (int m = 1; m <= 2; ++m, ++row) entries.emplace_back(row, m, 1);
    for (int m = 1; m <= 2; ++m, ++row)
      for (int i = m; i < 6; ++i) entries.emplace_back(row, 6 * (n - 1) + i, falling_factorial(i, m));
    Eigen::SparseMatrix<double> system(6 * n, 6 * n);
    system.setFromTriplets(entries.begin(), entries.end());
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(system);
    if (lu.info() != Eigen::Success) throw InputError("via path: singular system");
    coefficients_ = lu.solve(rhs);
  }

  Span span() const { return {times_.front(), times_.back()}; }

  // Position, velocity and acceleration at t in span().
  Vector3 operator()(double t) const {
    const Index last = static_cast<Index>(times_.size()) - 2;
    const Index k = std::clamp<Index>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin() - 1, 0, last);
    const double h = times_[k + 1] - times_[k], s = (t - times_[k]) / h;
    Vector3 state = Vector3::Zero();
    for (int i = 0; i < 6; ++i) {
      const double c = coefficients_[6 * k + i];
      state[0] += c * std::pow(s, i);
      if (i >= 1) state[1] += c * i * std::pow(s, i - 1) / h;
      if (i >= 2) state[2] += c * i * (i - 1) * std::pow(s, i - 2) / (h * h);
    }
    return state;
  }

 private:
  std::vector<double> times_;
  Vector coefficients_;
};

// First derivatives at the knots of the cubic spline with values q and second derivatives M there.
Matrix spline_velocities(const Vector& h, const Matrix& q, const Matrix& M) {
  const Index N = q.rows();
  Matrix qd(N, q.cols());
  for (Index i = 0; i < N - 1; ++i)
    qd.row(i) = (q.row(i + 1) - q.row(i)) / h[i] - h[i] * (2 * M.row(i) + M.row(i + 1)) / 6;
  qd.row(N - 1) = (q.row(N - 1) - q.row(N - 2)) / h[N - 2] + h[N - 2] * (M.row(N - 2) + 2 * M.row(N - 1)) / 6;
  return qd;
}

}  // namespace

Trajectory cycloidal_trajectory(const std::vector<CycloidalJoint>& joints, Index samples) {
  std::vector<Span> spans;
  for (const auto& joint : joints) {
    if (!(joint.period > 0)) throw InputError(fmt::format("trajectory period must be positive, got {}", joint.period));
    spans.push_back({0, joint.period});
  }
  return sample_joints(spans, samples, [&](Index j, double t) {
    const double T = joints[j].period, span = joints[j].end - joints[j].start;
    const double w = 2 * std::numbers::pi / T;
    return Vector3(joints[j].start + span / T * (t - std::sin(w * t) / w), span / T * (1 - std::cos(w * t)),
                   span / T * w * std::sin(w * t));
  });
}

Trajectory default_trajectory(Index joints) {
  Trajectory trajectory = cycloidal_trajectory(
      std::vector<CycloidalJoint>(joints, CycloidalJoint{0, std::numbers::pi, 10}), 1001);
  trajectory.source = "<built-in eq. (28): 0 -> 180 deg, T = 10 s, 1001 samples>";
  return trajectory;
}

Trajectory default_trajectory(const Robot& robot) {
  std::vector<CycloidalJoint> joints;
  bool within_limits = false;
  for (const Link& link : robot.links) {
    const JointLimits& limits = link.file_joint.limits;
    CycloidalJoint joint{0, std::numbers::pi, 10};
    if (!(limits.lower <= 0 && std::numbers::pi <= limits.upper) && limits.lower <= limits.upper) {
      within_limits = true;
      joint.start = std::clamp(0.0, limits.lower, limits.upper);
      joint.end = limits.upper - joint.start >= joint.start - limits.lower
                      ? std::min(joint.start + std::numbers::pi, limits.upper)
                      : std::max(joint.start - std::numbers::pi, limits.lower);
    }
    joints.push_back(joint);
  }
  Trajectory trajectory = default_trajectory(robot.joint_count());
  if (within_limits) {
    trajectory = cycloidal_trajectory(joints, 1001);
    trajectory.source = "<built-in eq. (28) within the joint limits: T = 10 s, 1001 samples>";
  }
  follow_mimic_joints(robot, trajectory);
  return trajectory;
}

void follow_mimic_joints(const Robot& robot, Trajectory& trajectory) {
  for (Index i = 0; i < robot.joint_count() && i < trajectory.joint_count(); ++i) {
    const std::optional<Mimic>& mimic = robot.links[i].mimic;
    if (!mimic) continue;
    trajectory.q.col(i) = (mimic->multiplier * trajectory.q.col(mimic->leader).array() + mimic->offset).matrix();
    trajectory.qd.col(i) = mimic->multiplier * trajectory.qd.col(mimic->leader);
    trajectory.qdd.col(i) = mimic->multiplier * trajectory.qdd.col(mimic->leader);
  }
}

std::vector<std::string> joint_limit_violations(const Robot& robot, const Trajectory& trajectory) {
  // A trajectory that reaches a limit exactly (the default one does) keeps it.
  const auto beyond = [](double value, double bound) { return value > bound + 1e-9 * std::max(1.0, std::abs(bound)); };
  std::vector<std::string> violations;
  for (Index j = 0; j < robot.joint_count() && j < trajectory.joint_count(); ++j) {
    const FileJoint& joint = robot.links[j].file_joint;
    const bool revolute = robot.links[j].joint == JointType::revolute;
    const std::string name = joint.name.empty() ? fmt::format("joint {}", j + 1) : fmt::format("joint {} ('{}')", j + 1, joint.name);
    for (Index s = 0; s < trajectory.sample_count(); ++s) {
      const double q = trajectory.q(s, j);
      if (beyond(q, joint.limits.upper) || beyond(-q, -joint.limits.lower)) {
        violations.push_back(fmt::format("{} leaves its position limits [{:.6g}, {:.6g}] {}: {:.6g} at sample {} (t = {:.6g} s)", name,
                                         joint.limits.lower, joint.limits.upper, revolute ? "rad" : "m", q, s + 1,
                                         trajectory.time[s]));
        break;
      }
    }
    for (Index s = 0; s < trajectory.sample_count(); ++s) {
      const double qd = trajectory.qd(s, j);
      if (beyond(std::abs(qd), joint.limits.velocity)) {
        violations.push_back(fmt::format("{} exceeds its velocity limit {:.6g} {}: {:.6g} at sample {} (t = {:.6g} s)", name,
                                         joint.limits.velocity, revolute ? "rad/s" : "m/s", qd, s + 1, trajectory.time[s]));
        break;
      }
    }
  }
  return violations;
}

Trajectory quintic_trajectory(const std::vector<QuinticJoint>& joints, Index samples) {
  std::vector<Span> spans;
  for (const auto& joint : joints) {
    if (!(joint.duration > 0))
      throw InputError(fmt::format("trajectory duration must be positive, got {}", joint.duration));
    spans.push_back({0, joint.duration});
  }
  return sample_joints(spans, samples, [&](Index j, double t) {
    const double T = joints[j].duration, span = joints[j].end - joints[j].start, s = t / T;
    return Vector3(joints[j].start + span * s * s * s * (10 - 15 * s + 6 * s * s),
                   span / T * 30 * s * s * (1 - s) * (1 - s), span / (T * T) * 60 * s * (1 - s) * (1 - 2 * s));
  });
}

Trajectory via_trajectory(const std::vector<ViaJoint>& joints, Index samples) {
  std::vector<QuinticSpline> paths;
  std::vector<Span> spans;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const auto& times = joints[j].times;
    if (times.size() < 2 || joints[j].positions.size() != times.size())
      throw InputError(fmt::format("via path of joint {}: needs at least 2 vias and one position per time", j + 1));
    for (std::size_t k = 0; k < times.size(); ++k) {
      if (!std::isfinite(times[k]) || !std::isfinite(joints[j].positions[k]) || times[k] < 0 ||
          (k > 0 && !(times[k] > times[k - 1])))
        throw InputError(fmt::format("via path of joint {}: times must be finite, non-negative and strictly "
                                     "increasing, and positions finite (via {})",
                                     j + 1, k));
    }
    paths.emplace_back(joints[j]);
    spans.push_back(paths.back().span());
  }
  return sample_joints(spans, samples, [&](Index j, double t) { return paths[j](t); });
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
  qd = spline_velocities(h, q, qdd);
}

void smooth_by_spline(const Vector& time, const Matrix& q, const Vector& noise, Matrix& smoothed, Matrix& qd,
                      Matrix& qdd) {
  const Index N = time.size();
  if (noise.size() != q.cols())
    throw InputError(fmt::format("smoothing: {} noise values for {} joints", noise.size(), q.cols()));
  // Joints without noise are interpolated, exactly as differentiate_by_spline does.
  differentiate_by_spline(time, q, qd, qdd);
  smoothed = q;
  if ((noise.array() == 0).all()) return;
  const Vector h = time.tail(N - 1) - time.head(N - 1);
  // In Green & Silverman's notation, with gamma the second derivatives at the N-2 inner knots:
  // Q^T g are g's jumps of slope at the inner knots, and integral g''^2 = gamma^T R gamma.
  std::vector<Eigen::Triplet<double>> q_entries, r_entries;
  for (Index i = 1; i < N - 1; ++i) {
    q_entries.emplace_back(i - 1, i - 1, 1 / h[i - 1]);
    q_entries.emplace_back(i, i - 1, -1 / h[i - 1] - 1 / h[i]);
    q_entries.emplace_back(i + 1, i - 1, 1 / h[i]);
    r_entries.emplace_back(i - 1, i - 1, (h[i - 1] + h[i]) / 3);
    if (i < N - 2) {
      r_entries.emplace_back(i - 1, i, h[i] / 6);
      r_entries.emplace_back(i, i - 1, h[i] / 6);
    }
  }
  Eigen::SparseMatrix<double> Q(N, N - 2), R(N - 2, N - 2);
  Q.setFromTriplets(q_entries.begin(), q_entries.end());
  R.setFromTriplets(r_entries.begin(), r_entries.end());
  const Eigen::SparseMatrix<double> QtQ = Q.transpose() * Q;
  // R + lambda Q^T Q is symmetric positive definite and pentadiagonal: one pattern for every lambda.
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  ldlt.analyzePattern(R + QtQ);

  for (Index j = 0; j < q.cols(); ++j) {
    if (noise[j] == 0) continue;
    if (!(noise[j] > 0) || !std::isfinite(noise[j]))
      throw InputError(fmt::format("smoothing: noise of joint {} must be finite and non-negative, got {}", j + 1,
                                   noise[j]));
    const Vector y = q.col(j);
    const double target = N * noise[j] * noise[j];  // sum of squared residuals: RMS residual = noise
    // The least-squares line, the limit lambda -> infinity: taken when it already fits within the noise.
    const double t_mean = time.mean(), y_mean = y.mean();
    const Vector dt = time.array() - t_mean;
    const double slope = dt.dot(y) / dt.squaredNorm();
    const Vector line = (y_mean + slope * dt.array()).matrix();
    if ((y - line).squaredNorm() <= target) {
      smoothed.col(j) = line;
      qd.col(j).setConstant(slope);
      qdd.col(j).setZero();
      continue;
    }
    // Minimising sum (y - g)^2 + lambda integral g''^2 gives (R + lambda Q^T Q) gamma = Q^T y and
    // g = y - lambda Q gamma; the residual grows with lambda (s^3) from 0, so bisect log lambda.
    Vector gamma, g;
    const auto residual = [&](double lambda) {
      ldlt.factorize(R + lambda * QtQ);
      if (ldlt.info() != Eigen::Success) throw InputError("smoothing spline: singular system (repeated times?)");
      gamma = ldlt.solve(Q.transpose() * y);
      g = y - lambda * (Q * gamma);
      return (y - g).squaredNorm();
    };
    // A start near the sample spacing: the spline's smoothing width is about (lambda * spacing)^(1/4).
    const double spacing = (time[N - 1] - time[0]) / (N - 1);
    double low = std::pow(spacing, 3), high = low;
    // 60 decades of lambda either way (15 of width) reach far below the spacing and beyond any duration.
    for (int k = 0; k < 60 && residual(low) > target; ++k) low /= 10;
    for (int k = 0; k < 60 && residual(high) < target; ++k) high *= 10;
    while (high > low * (1 + 1e-9)) {
      const double middle = std::sqrt(low * high);
      if (residual(middle) < target)
        low = middle;
      else
        high = middle;
    }
    residual(std::sqrt(low * high));
    Matrix M = Matrix::Zero(N, 1);
    M.col(0).segment(1, N - 2) = gamma;
    smoothed.col(j) = g;
    qd.col(j) = spline_velocities(h, g, M);
    qdd.col(j) = M;
  }
}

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

// A CSV trajectory file as given; with_derivatives tells whether it has qd and qdd columns.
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

std::string field_name(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

// More would not fit in memory (the reactions keep several numbers per sample and joint).
constexpr Index kMaxSamples = 1000000;

// Numbers kept per sample and joint: the motion (q, qd, qdd), and its reactions when analysed
// (the wrench and five magnitudes, ReactionHistory).
constexpr double kNumbersPerSampleAndJoint = 14;

Index read_samples(const yaml::Context& c, const YAML::Node& root, Index joints) {
  const YAML::Node node = root["samples"];
  const Index samples = node ? yaml::integer(c, node, "samples") : 1001;
  if (samples < 2) c.fail(node, "samples", fmt::format("must be at least 2, got {}", samples));
  if (samples > kMaxSamples) c.fail(node, "samples", fmt::format("must be at most {}, got {}", kMaxSamples, samples));
  require_memory(static_cast<double>(samples) * static_cast<double>(joints) * kNumbersPerSampleAndJoint * sizeof(double),
                 fmt::format("{}: {} samples x {} joints (the motion and its reactions, {} numbers each)", c.file,
                             samples, joints, kNumbersPerSampleAndJoint));
  return samples;
}

// The optional `joints` list: one mapping per joint of the robot, each checked against `keys`.
YAML::Node joint_list(const yaml::Context& c, const YAML::Node& root, Index joints,
                      const std::vector<std::string>& keys) {
  const YAML::Node list = root["joints"];
  if (!list) return list;
  if (!list.IsSequence() || static_cast<Index>(list.size()) != joints)
    c.fail(list, "joints", fmt::format("expected a list of {} entries (one per joint of the robot)", joints));
  for (Index j = 0; j < joints; ++j) yaml::check_keys(c, list[j], fmt::format("joints[{}]", j), keys);
  return list;
}

std::vector<double> numbers(const yaml::Context& c, const YAML::Node& node, const std::string& field) {
  if (!node.IsSequence()) c.fail(node, field, "expected a list of numbers");
  std::vector<double> values;
  for (std::size_t k = 0; k < node.size(); ++k)
    values.push_back(yaml::real(c, node[k], fmt::format("{}[{}]", field, k)));
  return values;
}

// Start, end and a positive time (cycloidal `period`, quintic `duration`) for every joint: the
// top-level values are defaults that the entries of `joints` override.
struct PointToPoint {
  double start, end, time;
};
std::vector<PointToPoint> read_point_to_point(const yaml::Context& c, const YAML::Node& root, Index joints,
                                              const char* time_key) {
  yaml::check_keys(c, root, "", {"type", "angle_unit", "samples", "start", "end", time_key, "joints"});
  const double scale = yaml::angle_scale(c, root);
  const auto read = [&](const YAML::Node& map, const std::string& parent, const char* key, double fallback) {
    const YAML::Node node = map[key];
    if (!node) return fallback;
    const double value = yaml::real(c, node, field_name(parent, key));
    if (std::string_view(key) == time_key && !(value > 0))
      c.fail(node, field_name(parent, key), fmt::format("must be positive, got {}", node.Scalar()));
    return value;
  };
  const PointToPoint common{read(root, "", "start", 0), read(root, "", "end", 180), read(root, "", time_key, 10)};
  std::vector<PointToPoint> result(joints, common);
  const YAML::Node list = joint_list(c, root, joints, {"start", "end", time_key});
  for (Index j = 0; j < joints; ++j) {
    if (list) {
      const std::string field = fmt::format("joints[{}]", j);
      result[j] = {read(list[j], field, "start", common.start), read(list[j], field, "end", common.end),
                   read(list[j], field, time_key, common.time)};
    }
    result[j].start *= scale;
    result[j].end *= scale;
  }
  return result;
}

// Times and positions of every joint: its own (in `joints`) or else the top-level ones.
std::vector<ViaJoint> read_via_joints(const yaml::Context& c, const YAML::Node& root, Index joints) {
  yaml::check_keys(c, root, "", {"type", "angle_unit", "samples", "times", "positions", "joints"});
  const double scale = yaml::angle_scale(c, root);
  const YAML::Node list = joint_list(c, root, joints, {"times", "positions"});
  std::vector<ViaJoint> result;
  for (Index j = 0; j < joints; ++j) {
    const std::string parent = list ? fmt::format("joints[{}]", j) : "";
    const auto pick = [&](const char* key) {
      if (list && list[j][key]) return std::pair{list[j][key], field_name(parent, key)};
      if (root[key]) return std::pair{root[key], std::string(key)};
      c.fail(list ? list[j] : root, field_name(parent, key), "missing required field");
    };
    const auto [times_node, times_field] = pick("times");
    const auto [positions_node, positions_field] = pick("positions");
    ViaJoint via{numbers(c, times_node, times_field), numbers(c, positions_node, positions_field)};
    if (via.times.size() < 2) c.fail(times_node, times_field, "expected at least 2 via times");
    if (via.times[0] < 0)
      c.fail(times_node[0], times_field + "[0]", fmt::format("must not be negative, got {}", via.times[0]));
    for (std::size_t k = 1; k < via.times.size(); ++k)
      if (!(via.times[k] > via.times[k - 1]))
        c.fail(times_node[k], fmt::format("{}[{}]", times_field, k),
               fmt::format("times must increase strictly ({} after {})", via.times[k], via.times[k - 1]));
    if (via.positions.size() != via.times.size())
      c.fail(positions_node, positions_field,
             fmt::format("expected {} positions (one per time of {}), got {}", via.times.size(), times_field,
                         via.positions.size()));
    for (double& position : via.positions) position *= scale;
    result.push_back(std::move(via));
  }
  return result;
}

// A CSV file of positions named by a YAML file, smoothed with the noise given there.
Trajectory load_referenced_csv(const yaml::Context& c, const YAML::Node& root, Index joints,
                               const std::vector<std::string>& names) {
  yaml::check_keys(c, root, "", {"type", "file", "smoothing"});
  const YAML::Node file = yaml::required(c, root, "", "file");
  std::filesystem::path csv = yaml::text(c, file, "file");
  if (csv.is_relative()) csv = std::filesystem::path(c.file).parent_path() / csv;
  if (csv.extension() != ".csv") c.fail(file, "file", fmt::format("expected a .csv file, got '{}'", file.Scalar()));
  if (!std::filesystem::exists(csv)) c.fail(file, "file", fmt::format("no such file '{}'", csv.string()));

  Vector noise = Vector::Zero(joints);
  const YAML::Node smoothing = root["smoothing"];
  if (smoothing) {
    const bool per_joint = smoothing.IsSequence();
    if (per_joint && static_cast<Index>(smoothing.size()) != joints)
      c.fail(smoothing, "smoothing",
             fmt::format("expected a number or a list of {} (one per joint of the robot)", joints));
    for (Index j = 0; j < joints; ++j) {
      const YAML::Node node = per_joint ? smoothing[j] : smoothing;
      const std::string field = per_joint ? fmt::format("smoothing[{}]", j) : "smoothing";
      noise[j] = yaml::real(c, node, field);
      if (noise[j] < 0)
        c.fail(node, field, fmt::format("must not be negative (0 interpolates), got {}", node.Scalar()));
    }
  }
  bool with_derivatives = false;
  Trajectory trajectory = read_csv_trajectory(csv.string(), joints, names, with_derivatives);
  if (with_derivatives) {
    if ((noise.array() > 0).any())
      c.fail(smoothing, "smoothing",
             fmt::format("{} gives velocities and accelerations: only positions can be smoothed", csv.string()));
  } else {
    const Matrix measured = trajectory.q;
    smooth_by_spline(trajectory.time, measured, noise, trajectory.q, trajectory.qd, trajectory.qdd);
  }
  return trajectory;
}

Trajectory load_trajectory_file(const std::string& path, Index joints, const std::vector<std::string>& names);

// Whether `path` is a YAML task set: checked before a task set loads it as one of its tasks, since
// a set that named itself (or one that names it) would otherwise recurse without end.
bool is_task_set_file(const std::string& path) {
  if (!path.ends_with(".yaml") && !path.ends_with(".yml")) return false;
  const YAML::Node root = load_yaml_file(path, "trajectory");
  return root.IsMap() && root["type"] && root["type"].IsScalar() && root["type"].Scalar() == "tasks";
}

// A task set: trajectory files (relative to this one), each with its share of the duty cycle.
Trajectory load_task_set(const yaml::Context& c, const YAML::Node& root, Index joints,
                         const std::vector<std::string>& names) {
  yaml::check_keys(c, root, "", {"type", "tasks"});
  const YAML::Node tasks = yaml::required(c, root, "", "tasks");
  if (!tasks.IsSequence() || tasks.size() == 0) c.fail(tasks, "tasks", "expected a non-empty list of tasks");
  std::vector<NamedTrajectory> parts;
  Index samples = 0;
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    const std::string field = fmt::format("tasks[{}]", k);
    const YAML::Node task = tasks[k];
    if (!task.IsMap()) c.fail(task, field, "expected a mapping with name, trajectory and weight");
    yaml::check_keys(c, task, field, {"name", "trajectory", "weight"});
    NamedTrajectory part;
    part.name = task["name"] ? yaml::text(c, task["name"], field + ".name") : field;
    for (const NamedTrajectory& other : parts)
      if (other.name == part.name) c.fail(task, field + ".name", fmt::format("task '{}' is named twice", part.name));
    part.weight = yaml::real_or(c, task, field, "weight", 1);
    if (!(part.weight > 0)) c.fail(task["weight"], field + ".weight", fmt::format("must be positive, got {}", part.weight));
    const YAML::Node file = yaml::required(c, task, field, "trajectory");
    std::filesystem::path path = yaml::text(c, file, field + ".trajectory");
    if (path.is_relative()) path = std::filesystem::path(c.file).parent_path() / path;
    if (is_task_set_file(path.string()))
      c.fail(file, field + ".trajectory", fmt::format("'{}' is itself a task set; task sets do not nest", path.string()));
    part.trajectory = load_trajectory_file(path.string(), joints, names);
    // The cap of one trajectory holds for the whole set, checked task by task so that a set of
    // many large tasks is refused before it is all in memory.
    samples += part.trajectory.sample_count();
    if (samples > kMaxSamples)
      c.fail(file, field + ".trajectory",
             fmt::format("the task set has {} samples with this task, more than the {} allowed in all", samples,
                         kMaxSamples));
    parts.push_back(std::move(part));
  }
  return combine_tasks(parts, c.file);
}

Trajectory load_yaml_trajectory(const std::string& path, Index joints, const std::vector<std::string>& names) {
  const yaml::Context c{path};
  const YAML::Node root = load_yaml_file(path, "trajectory");
  if (!root.IsMap()) c.fail(root, "(top level)", "expected a mapping");
  const YAML::Node type_node = yaml::required(c, root, "", "type");
  const std::string type = yaml::text(c, type_node, "type");
  Trajectory trajectory;
  if (type == "cycloidal") {
    std::vector<CycloidalJoint> cycloidal;
    for (const auto& joint : read_point_to_point(c, root, joints, "period"))
      cycloidal.push_back({joint.start, joint.end, joint.time});
    trajectory = cycloidal_trajectory(cycloidal, read_samples(c, root, joints));
  } else if (type == "quintic") {
    std::vector<QuinticJoint> quintic;
    for (const auto& joint : read_point_to_point(c, root, joints, "duration"))
      quintic.push_back({joint.start, joint.end, joint.time});
    trajectory = quintic_trajectory(quintic, read_samples(c, root, joints));
  } else if (type == "via") {
    trajectory = via_trajectory(read_via_joints(c, root, joints), read_samples(c, root, joints));
  } else if (type == "csv") {
    trajectory = load_referenced_csv(c, root, joints, names);
  } else if (type == "tasks") {
    trajectory = load_task_set(c, root, joints, names);
  } else {
    c.fail(type_node, "type", fmt::format("expected cycloidal, quintic, via, csv or tasks, got '{}'", type));
  }
  trajectory.source = path;
  return trajectory;
}

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Trajectory load_trajectory_file(const std::string& path, Index joints, const std::vector<std::string>& names) {
  if (ends_with(path, ".csv")) return load_csv_trajectory(path, joints, names);
  if (ends_with(path, ".yaml") || ends_with(path, ".yml")) return load_yaml_trajectory(path, joints, names);
  read_text_file(path, "trajectory");  // a missing file or a directory is named as such first
  throw InputError(fmt::format("{}: unknown trajectory format (expected .yaml, .yml or .csv)", path));
}

}  // namespace

Trajectory load_trajectory(const std::string& path, Index joints, const std::vector<std::string>& joint_names) {
  Trajectory trajectory = load_trajectory_file(path, joints, joint_names);
  // Finite inputs can still give an infinite motion (a period of 1e-300 s, vias 1e-300 s apart).
  const std::pair<const char*, const Matrix*> quantities[] = {
      {"position", &trajectory.q}, {"velocity", &trajectory.qd}, {"acceleration", &trajectory.qdd}};
  for (const auto& [name, values] : quantities)
    for (Index s = 0; s < values->rows(); ++s)
      for (Index j = 0; j < values->cols(); ++j)
        if (!std::isfinite((*values)(s, j)))
          throw InputError(fmt::format("{}: the {} of joint {} at t = {} s (sample {}) is not finite: the motion is too "
                                       "fast for doubles (a period, duration or time between vias too short?)",
                                       path, name, j + 1, trajectory.time[s], s + 1));
  return trajectory;
}

}  // namespace cfw
