// A serial chain described by standard Denavit-Hartenberg parameters (the paper's appendix):
// frame F_{i+1} is fixed to link i and T_i = Rz(theta_i) Tz(b_i) Tx(a_i) Rx(alpha_i) maps F_i to
// F_{i+1}; joint i moves along or about Z_i. Link data are given in F_{i+1}.
#pragma once

#include <cfw/types.hpp>

#include <string>
#include <vector>

namespace cfw {

enum class JointType { revolute, prismatic };

struct Link {
  std::string name;
  JointType joint = JointType::revolute;
  double a = 0, b = 0, alpha = 0, theta = 0;  // metres and radians; b (prismatic) or theta
                                              // (revolute) is the offset added to q_i
  double mass = 0;
  Vector3 com = Vector3::Zero();              // from O_{i+1}, in F_{i+1}
  Matrix3 inertia_com = Matrix3::Zero();      // about the COM, in F_{i+1} axes (tensor)
};

struct Robot {
  std::string name;
  std::string source;  // file it was read from, or "<built-in>"
  Vector3 gravity{0, 0, -9.81};  // in the base frame F_1
  std::vector<Link> links;

  Index joint_count() const { return static_cast<Index>(links.size()); }
  // The ten inertial parameters of every link stacked (see types.hpp for their order).
  Vector inertial_parameters() const;
  // A copy whose links carry the given stacked inertial parameters (must describe positive masses).
  Robot with_inertial_parameters(const Vector& parameters) const;
};

// Ten inertial parameters about O_{i+1} from mass, COM and inertia about the COM, and back.
Eigen::Matrix<double, 10, 1> link_parameters(double mass, const Vector3& com, const Matrix3& inertia_com);
struct MassProperties {
  double mass = 0;
  Vector3 com = Vector3::Zero();
  Matrix3 inertia_com = Matrix3::Zero();
};
MassProperties mass_properties(const Eigen::Ref<const Eigen::Matrix<double, 10, 1>>& parameters);
// Inertia tensor about O_{i+1} from the parameter vector.
Matrix3 inertia_about_origin(const Eigen::Ref<const Eigen::Matrix<double, 10, 1>>& parameters);

// Physical realizability of one link's inertial parameters. Eigenvalue tests allow round-off of
// kRealizabilityTolerance times the largest eigenvalue.
inline constexpr double kRealizabilityTolerance = 1e-9;
struct Realizability {
  bool positive_mass = false;
  bool inertia_positive_definite = false;  // inertia about the COM (a zero moment within round-off passes)
  bool triangle_inequality = false;        // principal moments: each <= sum of the other two
  bool pseudo_inertia_psd = false;         // 4x4 pseudo-inertia about O_{i+1}
  Vector3 principal_moments = Vector3::Zero();
  bool realizable() const { return positive_mass && inertia_positive_definite && triangle_inequality; }
  std::string describe() const;  // one line in plain words
};
Realizability check_realizability(const Eigen::Ref<const Eigen::Matrix<double, 10, 1>>& parameters);

// Reads a robot file (YAML, documented in README.md). Throws InputError naming file, line, field.
Robot load_robot(const std::string& path);
Robot parse_robot(const std::string& text, const std::string& source_name);
// The paper's PUMA 560 (data/robots/puma560.yaml, embedded at build time).
Robot default_robot();
const std::string& default_robot_text();

}  // namespace cfw
