#include <cfw/error.hpp>
#include <cfw/robot.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace cfw {


namespace {
// m (|c|^2 1 - c c^T): the parallel-axis term between the COM and the origin.
Matrix3 parallel_axis(double mass, const Vector3& com) {
  return mass * (com.squaredNorm() * Matrix3::Identity() - com * com.transpose());
}
}  // namespace

LinkParameters link_parameters(double mass, const Vector3& com, const Matrix3& inertia_com) {
  const Matrix3 inertia = inertia_com + parallel_axis(mass, com);
  LinkParameters p;
  p << mass, mass * com, inertia(0, 0), inertia(1, 1), inertia(2, 2), inertia(0, 1), inertia(1, 2),
      inertia(0, 2);
  return p;
}

Matrix3 inertia_about_origin(const Eigen::Ref<const LinkParameters>& p) {
  Matrix3 inertia;
  using namespace inertial;
  inertia << p[xx], p[xy], p[xz],  //
      p[xy], p[yy], p[yz],         //
      p[xz], p[yz], p[zz];
  return inertia;
}

MassProperties mass_properties(const Eigen::Ref<const LinkParameters>& p) {
  MassProperties props;
  props.mass = p[inertial::mass];
  props.com = props.mass != 0 ? Vector3(p.segment<3>(inertial::first_moment) / props.mass) : Vector3::Zero();
  props.inertia_com = inertia_about_origin(p) - parallel_axis(props.mass, props.com);
  return props;
}

void set_dh_parameters(Link& link, const DhParameters& dh) {
  const auto rz = [](double angle) { return Placement{Eigen::AngleAxisd(angle, Vector3::UnitZ()).toRotationMatrix(), Vector3::Zero()}; };
  const auto rx = [](double angle) { return Placement{Eigen::AngleAxisd(angle, Vector3::UnitX()).toRotationMatrix(), Vector3::Zero()}; };
  const Placement tz{Matrix3::Identity(), Vector3(0, 0, dh.b)}, tx{Matrix3::Identity(), Vector3(dh.a, 0, 0)};
  // Rz(theta) Tz(b) commutes with the joint's own motion, so the offsets may sit on either side of it.
  if (dh.convention == DhConvention::standard) {
    link.joint_placement = Placement{};
    link.link_placement = rz(dh.theta) * tz * tx * rx(dh.alpha);
  } else {
    link.joint_placement = rx(dh.alpha) * tx * rz(dh.theta) * tz;
    link.link_placement = Placement{};
  }
  link.dh = dh;
}

Vector Robot::inertial_parameters() const {
  Vector parameters(joint_count() * kLinkParameters);
  for (Index i = 0; i < joint_count(); ++i) {
    const Link& link = links[i];
    parameters.segment<10>(i * kLinkParameters) = link_parameters(link.mass, link.com, link.inertia_com);
  }
  return parameters;
}

Robot Robot::with_inertial_parameters(const Vector& parameters) const {
  if (parameters.size() != joint_count() * kLinkParameters)
    throw Error(fmt::format("inertial parameter vector has {} entries, expected {}", parameters.size(),
                            joint_count() * kLinkParameters));
  Robot copy = *this;
  for (Index i = 0; i < joint_count(); ++i) {
    const MassProperties props = mass_properties(parameters.segment<10>(i * kLinkParameters));
    copy.links[i].mass = props.mass;
    copy.links[i].com = props.com;
    copy.links[i].inertia_com = props.inertia_com;
  }
  return copy;
}

Realizability check_realizability(const Eigen::Ref<const LinkParameters>& p, double size) {
  Realizability r;
  const MassProperties props = mass_properties(p);
  r.positive_mass = props.mass > 0;
  const Matrix3 inertia = inertia_about_origin(p);
  if (!r.positive_mass) {
    r.pseudo_inertia_psd = p.isZero(0);
    return r;
  }
  // The link's scale: the mass's RMS distance from the origin, tr(Sigma) / m with Sigma the second
  // moments (NOTES.md 5), or the geometry's extent; round-off in the COM inertia is eps of it.
  const double rms_radius_squared = std::abs(0.5 * inertia.trace()) / props.mass;
  r.tolerance = kRealizabilityTolerance * props.mass * std::max(rms_radius_squared, size * size);
  const Eigen::SelfAdjointEigenSolver<Matrix3> eigen(props.inertia_com, Eigen::EigenvaluesOnly);
  r.principal_moments = eigen.eigenvalues();
  const Vector3& e = r.principal_moments;
  r.inertia_positive_definite = e.minCoeff() >= -r.tolerance;
  r.triangle_inequality = e[0] <= e[1] + e[2] + r.tolerance && e[1] <= e[0] + e[2] + r.tolerance &&
                          e[2] <= e[0] + e[1] + r.tolerance;
  // The second moments about the COM along the principal axes, (e_j + e_k - e_i) / 2: J >= 0 iff
  // all are >= 0 (Schur complement of m), and each that is zero removes one dimension of the mass.
  const Vector3 second_moments = Vector3::Constant(0.5 * e.sum()) - e;
  r.pseudo_inertia_psd = second_moments.minCoeff() >= -r.tolerance;
  const auto spanned = (second_moments.array() > r.tolerance).count();
  r.extent = static_cast<Realizability::Extent>(spanned);
  return r;
}

double realizability_size(const Link& link) {
  if (link.geometry.empty()) return 0;
  const Eigen::AlignedBox3d box = link.geometry.bounds();
  double farthest = 0;
  for (int corner = 0; corner < 8; ++corner)
    farthest = std::max(farthest, box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)).norm());
  return farthest;
}

std::string Realizability::describe() const {
  if (!positive_mass) return "not realizable: mass is not positive";
  const std::string moments =
      fmt::format("principal moments about the COM {:.6g}, {:.6g}, {:.6g} kg m^2", principal_moments[0],
                  principal_moments[1], principal_moments[2]);
  if (!inertia_positive_definite) return "not realizable: inertia about the COM is not positive definite (" + moments + ")";
  if (!triangle_inequality) return "not realizable: principal moments violate the triangle inequality (" + moments + ")";
  static constexpr const char* kExtent[] = {"a point mass", "mass on a line", "mass in a plane"};
  if (degenerate())
    return fmt::format("degenerate (realizable only as an idealisation: {}; {})", kExtent[static_cast<int>(extent)],
                       moments);
  return "realizable (" + moments + ")";
}

}  // namespace cfw
