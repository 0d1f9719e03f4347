// Trajectories: the type's checks, and the generated motions (eq. (28), quintic, via points; the
// defaults for a robot). Splines: spline.cpp; files: trajectory_csv.cpp, trajectory_yaml.cpp.
#include <cfw/error.hpp>
#include <cfw/trajectory.hpp>

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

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

}  // namespace cfw
