// The paper's seven point-mass model (section II): per link, point masses at seven vertices of a
// box centred at the link frame origin O_{i+1}, with half-sides from eqs. (11)-(13) applied to
// the inertia about O_{i+1}. The design variables are the 7n point masses.
#include "../cloud/point_set.hpp"

#include <cfw/error.hpp>
#include <cfw/plugin.hpp>

#include <Eigen/QR>
#include <fmt/format.h>

#include <array>
#include <limits>

namespace {

using cfw::Index;
using cfw::Matrix;
using cfw::Vector;
using cfw::Vector3;

constexpr Index kPoints = 7;
// Vertex signs of the table under eq. (24): the vertex (-,-,-) is the one left out.
constexpr std::array<std::array<int, 3>, kPoints> kVertexSigns{{
    {+1, +1, +1}, {+1, +1, -1}, {-1, +1, -1}, {-1, +1, +1}, {-1, -1, +1}, {+1, -1, +1}, {+1, -1, -1}}};

class SevenPointModel final : public cfw::Model {
 public:
  explicit SevenPointModel(const cfw::Options& options)
      : nonnegative_(options.boolean("nonnegative")),
        mass_min_factor_(options.real("mass_min_factor")),
        mass_max_factor_(options.real("mass_max_factor")) {
    cfw::point_set::check_mass_factors("sevenpoint", mass_min_factor_, mass_max_factor_);
  }

  static cfw::PluginInfo info() {
    return {cfw::PluginKind::model,
            "sevenpoint",
            "1.0.0",
            "the paper's seven equimomental point masses per link, at box vertices centred at O_{i+1}",
            cfw::point_set::mass_options(),
            ""};
  }

  cfw::Parametrisation parametrise(const cfw::Robot& robot) override {
    const Index n = robot.joint_count();
    positions_.assign(n, {});
    cfw::Parametrisation p;
    Matrix map = Matrix::Zero(n * cfw::kLinkParameters, n * kPoints);
    p.offset = Vector::Zero(n * cfw::kLinkParameters);
    p.lower = Vector::Constant(n * kPoints, nonnegative_ ? 0.0 : -std::numeric_limits<double>::infinity());
    p.upper = Vector::Constant(n * kPoints, std::numeric_limits<double>::infinity());
    p.linear.matrix = Matrix::Zero(n, n * kPoints);
    p.linear.lower.resize(n);
    p.linear.upper.resize(n);
    p.start.resize(n * kPoints);

    for (Index i = 0; i < n; ++i) {
      const cfw::Link& link = robot.links[i];
      const auto parameters = cfw::link_parameters(link.mass, link.com, link.inertia_com);
      const Vector3 half = half_sides(link, cfw::inertia_about_origin(parameters));
      auto block = map.block(i * cfw::kLinkParameters, i * kPoints, cfw::kLinkParameters, kPoints);
      for (Index j = 0; j < kPoints; ++j) {
        const auto& s = kVertexSigns[j];
        positions_[i][j] = Vector3(s[0] * half.x(), s[1] * half.y(), s[2] * half.z());
        block.col(j) = cfw::point_set::unit_point_parameters(positions_[i][j]);
        p.variable_names.push_back(fmt::format("{}.m{}", link.name, j + 1));
      }
      // Conditions (1)-(10); (8)-(10) hold by the choice of h, so the solution is exact.
      const Vector masses = block.colPivHouseholderQr().solve(parameters);
      const double residual = (block * masses - parameters).norm();
      if (!(residual <= 1e-9 * parameters.norm()))
        throw cfw::InputError(fmt::format("model sevenpoint: link '{}': the seven point masses cannot reproduce its "
                                          "mass, COM and inertia (relative residual {:.3g})",
                                          link.name, residual / parameters.norm()));
      p.start.segment(i * kPoints, kPoints) = masses;
      // With non-negative masses the total-mass limit bounds each one too; saying so explicitly
      // changes nothing but gives bound-based algorithms (MMA, CCSAQ) a finite box.
      if (nonnegative_) p.upper.segment(i * kPoints, kPoints).setConstant(mass_max_factor_ * link.mass);
      p.linear.matrix.block(i, i * kPoints, 1, kPoints).setOnes();
      p.linear.lower[i] = mass_min_factor_ * link.mass;
      p.linear.upper[i] = mass_max_factor_ * link.mass;
      p.linear.names.push_back(fmt::format("{} total mass (eq. 23b)", link.name));
    }
    p.map = map.sparseView();
    return p;
  }

  std::optional<cfw::RealizableVariant> realizable_variant() const override {
    return cfw::point_set::nonnegative_variant(nonnegative_);
  }

  std::vector<cfw::PointMass> point_masses(const cfw::VectorRef& x, Index link) const override {
    std::vector<cfw::PointMass> points;
    for (Index j = 0; j < kPoints; ++j) points.push_back({x[link * kPoints + j], positions_.at(link)[j]});
    return points;
  }

 private:
  // Eqs. (11)-(13) with the inertia about O_{i+1}; condition (14) makes them real.
  static Vector3 half_sides(const cfw::Link& link, const cfw::Matrix3& inertia) {
    const double xx = inertia(0, 0), yy = inertia(1, 1), zz = inertia(2, 2);
    const Vector3 squared = Vector3(-xx + yy + zz, xx - yy + zz, xx + yy - zz) / (2 * link.mass);
    for (int axis = 0; axis < 3; ++axis)
      if (!(squared[axis] > 0))
        throw cfw::InputError(fmt::format(
            "model sevenpoint: link '{}' violates condition (14): about O_{{i+1}} the moments of inertia give "
            "h_{}^2 = {:.6g} <= 0 (inertia diagonal {:.6g}, {:.6g}, {:.6g}), so no box of point masses fits",
            link.name, "xyz"[axis], squared[axis], xx, yy, zz));
    return squared.cwiseSqrt();
  }

  bool nonnegative_;
  double mass_min_factor_, mass_max_factor_;
  std::vector<std::array<Vector3, kPoints>> positions_;
};

}  // namespace

CFW_EXPORT_MODEL(SevenPointModel)
