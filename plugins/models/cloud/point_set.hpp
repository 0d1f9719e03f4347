// Point-set models: every link's mass is a set of point masses at fixed positions in its frame
// L_i (F_{i+1} in standard DH), and the design variables are those masses. The cloud plugin is
// the general case (positions from a file); sevenpoint, eightpoint and fourpoint are clouds whose
// positions are constructed from the link's own inertia. The unit-point parameters are also used
// by the counterweight plugin.
//
// Header-only, so that each plugin .so carries its own (hidden) copy.
#pragma once

#include <cfw/error.hpp>
#include <cfw/plugin.hpp>

#include <Eigen/QR>
#include <fmt/format.h>

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cfw::point_set {

using cfw::LinkParameters;

// The ten inertial parameters of a unit point mass at d, about L_i's origin (order of types.hpp:
// mass, first moment, inertia tensor entries Ixx Iyy Izz Ixy Iyz Ixz).
inline LinkParameters unit_point_parameters(const Vector3& d) {
  LinkParameters p;
  p << 1, d, d.y() * d.y() + d.z() * d.z(), d.z() * d.z() + d.x() * d.x(), d.x() * d.x() + d.y() * d.y(),
      -d.x() * d.y(), -d.y() * d.z(), -d.x() * d.z();
  return p;
}

// The 10 x k matrix A whose column j is unit_point_parameters(points[j]): A m are the link's
// parameters for point masses m.
inline Matrix parameter_matrix(const std::vector<Vector3>& points) {
  Matrix a(kLinkParameters, static_cast<Index>(points.size()));
  for (std::size_t j = 0; j < points.size(); ++j) a.col(static_cast<Index>(j)) = unit_point_parameters(points[j]);
  return a;
}

inline const char* parameter_name(Index k) {
  static constexpr std::array<const char*, 10> names{"mass", "m*cx", "m*cy", "m*cz", "Ixx", "Iyy", "Izz", "Ixy", "Iyz", "Ixz"};
  return names.at(static_cast<std::size_t>(k));
}
inline const char* parameter_unit(Index k) { return k == 0 ? "kg" : k < 4 ? "kg m" : "kg m^2"; }

// Relative residual above which a point set is said not to represent a link.
inline constexpr double kFitTolerance = 1e-9;

// The least-norm masses m minimising |A m - phi| (complete orthogonal decomposition: among all
// least-squares solutions the one of least |m|), with what is needed to judge the fit.
struct Fit {
  Vector masses;
  Index rank = 0;                   // of A: how many independent parameter combinations the points reach
  double relative_residual = 0;     // |A m - phi| / |phi|
  Index worst_parameter = 0;        // the parameter the fit misses most
  double worst_error = 0;           // (A m - phi) at that parameter
  bool exact() const { return relative_residual <= kFitTolerance; }
};

inline Fit least_norm_fit(const Matrix& a, const LinkParameters& phi) {
  Fit fit;
  if (a.cols() == 0) {
    fit.masses.resize(0);
    fit.relative_residual = 1;
    fit.worst_error = -phi.cwiseAbs().maxCoeff(&fit.worst_parameter);
    return fit;
  }
  const Eigen::CompleteOrthogonalDecomposition<Matrix> cod(a);
  fit.rank = cod.rank();
  fit.masses = cod.solve(phi);
  const LinkParameters residual = a * fit.masses - phi;
  fit.relative_residual = residual.norm() / phi.norm();
  residual.cwiseAbs().maxCoeff(&fit.worst_parameter);
  fit.worst_error = residual[fit.worst_parameter];
  return fit;
}

// Half-sides of the paper's box (eqs. 11-13) for the inertia about O_{i+1}:
// h_x^2 = (-Ixx + Iyy + Izz) / 2m, and cyclically; condition (14) (each h^2 > 0) makes them real.
// Then the eight masses m_j at (+-h_x, +-h_y, +-h_z) with sum m_j = m have sum m_j (y^2 + z^2) =
// m (h_y^2 + h_z^2) = Ixx, and so on: the diagonal of eqs. (8)-(10) holds whatever the m_j.
inline Vector3 box_half_sides(const std::string& plugin, const Link& link, const Matrix3& inertia) {
  const double xx = inertia(0, 0), yy = inertia(1, 1), zz = inertia(2, 2);
  const Vector3 squared = Vector3(-xx + yy + zz, xx - yy + zz, xx + yy - zz) / (2 * link.mass);
  for (int axis = 0; axis < 3; ++axis)
    if (!(squared[axis] > 0))
      throw InputError(fmt::format(
          "model {}: link '{}' violates condition (14): about O_{{i+1}} the moments of inertia give "
          "h_{}^2 = {:.6g} <= 0 (inertia diagonal {:.6g}, {:.6g}, {:.6g}), so no box of point masses fits",
          plugin, link.name, "xyz"[axis], squared[axis], xx, yy, zz));
  return squared.cwiseSqrt();
}

// The vertices (s_x h_x, s_y h_y, s_z h_z) of every link's box (box_half_sides, about O_{i+1}), one
// per sign triple, in the order of `signs`.
template <std::size_t N>
std::vector<std::vector<Vector3>> box_vertices(const std::string& plugin, const Robot& robot,
                                               const std::array<std::array<int, 3>, N>& signs) {
  std::vector<std::vector<Vector3>> points;
  for (const Link& link : robot.links) {
    const Vector3 half = box_half_sides(plugin, link, inertia_about_origin(link_parameters(link.mass, link.com, link.inertia_com)));
    auto& vertices = points.emplace_back();
    for (const auto& s : signs) vertices.emplace_back(s[0] * half.x(), s[1] * half.y(), s[2] * half.z());
  }
  return points;
}

// The options every point-set model shares.
inline std::vector<OptionSpec> mass_options() {
  return {{"nonnegative", OptionType::boolean, "false",
           "bound every point mass at >= 0, which makes every design physically realizable (false: signed masses, "
           "the paper's formulation)",
           {}},
          {"mass_min_factor", OptionType::real, "1", "each link's total mass >= this x its original mass", {},
           above(0, 1e6)},
          {"mass_max_factor", OptionType::real, "5",
           "each link's total mass <= this x its original mass (>= mass_min_factor)", {}, above(0, 1e6)}};
}

// The realizable variant of a point-set model with signed masses: non-negative ones.
inline std::optional<RealizableVariant> nonnegative_variant(bool nonnegative) {
  if (nonnegative) return std::nullopt;
  return RealizableVariant{"nonnegative", "true",
                           "restricts the design to non-negative point masses, which is always realizable"};
}

// What the two mass-factor ranges cannot say: the upper factor is not below the lower one.
inline void check_mass_factors(const std::string& plugin, double mass_min_factor, double mass_max_factor) {
  if (!(mass_max_factor >= mass_min_factor))
    throw OptionError(fmt::format("model {}: option mass_max_factor ({}) must be >= mass_min_factor ({})", plugin,
                                  mass_max_factor, mass_min_factor));
}

// A point-set model: subclasses give the positions, this class builds the parametrisation.
class PointSetModel : public Model {
 public:
  PointSetModel(std::string plugin, const Options& options)
      : plugin_(std::move(plugin)),
        nonnegative_(options.boolean("nonnegative")),
        mass_min_factor_(options.real("mass_min_factor")),
        mass_max_factor_(options.real("mass_max_factor")) {
    check_mass_factors(plugin_, mass_min_factor_, mass_max_factor_);
  }

  // Per link: the point masses A_i m_i (no offset); bounds from `nonnegative`; one linear
  // constraint per link on the total mass (eq. 23b); the start is the least-norm equimomental
  // masses, which reproduce the original link exactly (checked: else an error naming the link).
  Parametrisation parametrise(const Robot& robot) override {
    const Index n = robot.joint_count();
    positions_ = positions(robot);
    if (static_cast<Index>(positions_.size()) != n)
      throw Error(fmt::format("model {}: {} point sets for {} links", plugin_, positions_.size(), n));
    first_.assign(n + 1, 0);
    for (Index i = 0; i < n; ++i) first_[i + 1] = first_[i] + static_cast<Index>(positions_[i].size());
    const Index nx = first_[n];
    const double infinity = std::numeric_limits<double>::infinity();

    Parametrisation p;
    Matrix map = Matrix::Zero(n * kLinkParameters, nx);
    p.offset = Vector::Zero(n * kLinkParameters);
    p.lower = Vector::Constant(nx, nonnegative_ ? 0.0 : -infinity);
    p.upper = Vector::Constant(nx, infinity);
    p.linear.matrix = Matrix::Zero(n, nx);
    p.linear.lower.resize(n);
    p.linear.upper.resize(n);
    p.start.resize(nx);
    for (Index i = 0; i < n; ++i) {
      const Link& link = robot.links[i];
      const Index k = first_[i + 1] - first_[i];
      const Matrix a = parameter_matrix(positions_[i]);
      map.block(i * kLinkParameters, first_[i], kLinkParameters, k) = a;
      const LinkParameters phi = link_parameters(link.mass, link.com, link.inertia_com);
      const Fit fit = least_norm_fit(a, phi);
      if (!fit.exact())
        throw InputError(fmt::format(
            "model {}: link '{}' cannot be represented by {}: their 10 x {} system has rank {} (10 needed for an "
            "arbitrary link), and the closest fit misses the link's {} by {:.6g} {} (relative residual {:.3g}); "
            "equimomental points must not all lie on one line or in one plane, and must spread like the link's inertia",
            plugin_, link.name, describe_points(i), k, fit.rank, parameter_name(fit.worst_parameter), fit.worst_error,
            parameter_unit(fit.worst_parameter), fit.relative_residual));
      p.start.segment(first_[i], k) = fit.masses;
      // With non-negative masses the total-mass limit bounds each one too; saying so explicitly
      // changes nothing but gives bound-based algorithms (MMA, CCSAQ) a finite box.
      if (nonnegative_) p.upper.segment(first_[i], k).setConstant(mass_max_factor_ * link.mass);
      p.linear.matrix.block(i, first_[i], 1, k).setOnes();
      p.linear.lower[i] = mass_min_factor_ * link.mass;
      p.linear.upper[i] = mass_max_factor_ * link.mass;
      p.linear.names.push_back(total_mass_name(link));
      for (Index j = 0; j < k; ++j) p.variable_names.push_back(fmt::format("{}.m{}", link.name, j + 1));
    }
    p.map = map.sparseView();
    return p;
  }

  std::optional<RealizableVariant> realizable_variant() const override { return nonnegative_variant(nonnegative_); }

  std::vector<PointMass> point_masses(const VectorRef& x, Index link) const override {
    std::vector<PointMass> points;
    const auto& positions = positions_.at(static_cast<std::size_t>(link));
    for (std::size_t j = 0; j < positions.size(); ++j)
      points.push_back({x[first_.at(link) + static_cast<Index>(j)], positions[j]});
    return points;
  }

 protected:
  // The point positions of every link, in L_i (throws InputError naming the link or file).
  virtual std::vector<std::vector<Vector3>> positions(const Robot& robot) = 0;
  // For error messages: "its 4 points (file.yaml:12)" and the like.
  virtual std::string describe_points(Index link) const {
    return fmt::format("its {} points", positions_.at(static_cast<std::size_t>(link)).size());
  }
  // The name of link's total-mass constraint in reports.
  virtual std::string total_mass_name(const Link& link) const { return fmt::format("{} total mass", link.name); }
  const std::string& plugin() const { return plugin_; }

 private:
  std::string plugin_;
  bool nonnegative_;
  double mass_min_factor_, mass_max_factor_;
  std::vector<std::vector<Vector3>> positions_;
  std::vector<Index> first_;  // first variable of each link, and the total at the end
};

}  // namespace cfw::point_set
