// The start point of a solve: the robot as given, or the feasible design nearest to it
// (cfw/optimization.hpp, StartPoint).
#include <cfw/least_squares.hpp>
#include <cfw/optimization.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace cfw {

namespace {

// Per-parameter weights that put each link's parameters on its own scale (StartPoint): the
// mass in units of m, the first moment of m L, the inertia of m L^2.
Vector parameter_scales(const Vector& original) {
  Vector scale(original.size());
  for (Index link = 0; link < original.size() / kLinkParameters; ++link) {
    const auto phi = original.segment<kLinkParameters>(link * kLinkParameters);
    const double mass = std::max(std::abs(phi[inertial::mass]), 1e-12);
    const double trace = std::abs(phi.segment<3>(inertial::moments).sum());
    const double length = std::max(std::sqrt(trace / (2 * mass)), 1e-6);
    scale.segment<kLinkParameters>(link * kLinkParameters) << 1 / mass, Vector3::Constant(1 / (mass * length)),
        Eigen::Matrix<double, 6, 1>::Constant(1 / (mass * length * length));
  }
  return scale;
}

// Within the bounds, and within the linear rows' limits up to round-off (what the fit holds).
bool feasible(const Parametrisation& p, const Vector& x) {
  if ((x.array() < p.lower.array()).any() || (x.array() > p.upper.array()).any()) return false;
  for (Index r = 0; r < p.linear.count(); ++r) {
    const double ax = p.linear.matrix.row(r).dot(x), lower = p.linear.lower[r], upper = p.linear.upper[r];
    if (ax < lower - 1e-9 * std::max(1.0, std::abs(lower)) || ax > upper + 1e-9 * std::max(1.0, std::abs(upper)))
      return false;
  }
  return true;
}

// Linear rows held by the fit outweigh the parameters by this factor: they are limits, the
// parameters a preference.
constexpr double kLinearRowWeight = 1e6;

// min |D (map x + offset - original)|^2 + sum_r (W_r (A_r x - t_r))^2 over lower <= x, with
// x = lower + z (finite lower) or x = z+ - z- (free), z >= 0.
Vector fit(const Parametrisation& p, const Vector& original, const Vector& scale) {
  const Index nx = p.variable_count(), rows = p.map.rows() + p.linear.count();
  std::vector<Index> free;
  for (Index i = 0; i < nx; ++i)
    if (!std::isfinite(p.lower[i])) free.push_back(i);
  const Index columns = nx + static_cast<Index>(free.size());
  Matrix K(rows, columns);
  Vector h(rows);
  const Vector shift = p.lower.unaryExpr([](double l) { return std::isfinite(l) ? l : 0.0; });
  Matrix M(rows, nx);
  M.topRows(p.map.rows()) = scale.asDiagonal() * Matrix(p.map);
  h.head(p.map.rows()) = scale.cwiseProduct(original - p.offset);
  if (p.linear.count() > 0) {
    const Vector target = (p.linear.matrix * p.start).cwiseMax(p.linear.lower).cwiseMin(p.linear.upper);
    for (Index r = 0; r < p.linear.count(); ++r) {
      const double size = std::max(std::abs(target[r]), p.linear.matrix.row(r).cwiseAbs().maxCoeff() * 1e-12);
      const double weight = size > 0 ? kLinearRowWeight / size : 0;
      M.row(p.map.rows() + r) = weight * p.linear.matrix.row(r);
      h[p.map.rows() + r] = weight * target[r];
    }
  }
  h -= M * shift;
  K.leftCols(nx) = M;
  for (std::size_t k = 0; k < free.size(); ++k) K.col(nx + static_cast<Index>(k)) = -M.col(free[k]);
  const Vector z = nonnegative_least_squares(K, h);
  Vector x = shift + z.head(nx);
  for (std::size_t k = 0; k < free.size(); ++k) x[free[k]] -= z[nx + static_cast<Index>(k)];
  return x.cwiseMin(p.upper);
}

// The largest per-link relative distance, on each link's scale, of x's parameters from the original's.
double largest_link_distance(const Parametrisation& p, const Vector& x, const Vector& original, const Vector& scale) {
  const Vector difference = scale.cwiseProduct(p.map * x + p.offset - original), scaled = scale.cwiseProduct(original);
  double largest = 0;
  for (Index at = 0; at < original.size(); at += kLinkParameters)
    largest = std::max(largest, difference.segment<kLinkParameters>(at).norm() / scaled.segment<kLinkParameters>(at).norm());
  return largest;
}

}  // namespace

StartPoint nearest_design(const Parametrisation& p, const Vector& original) {
  StartPoint start;
  const Vector scale = parameter_scales(original);
  start.model_start_is_original = largest_link_distance(p, p.start, original, scale) <= kSameDesign;
  start.model_start = feasible(p, p.start);
  start.x = start.model_start ? p.start : fit(p, original, scale);
  const Vector parameters = p.map * start.x + p.offset;
  const Vector difference = scale.cwiseProduct(parameters - original);
  const Vector scaled = scale.cwiseProduct(original);
  for (Index at = 0; at < original.size(); at += kLinkParameters) {
    start.link_distance.push_back(difference.segment<kLinkParameters>(at).norm() /
                                  scaled.segment<kLinkParameters>(at).norm());
    const MassProperties from = mass_properties(parameters.segment<kLinkParameters>(at)),
                         to = mass_properties(original.segment<kLinkParameters>(at));
    start.com_offset.push_back((from.com - to.com).norm());
    start.inertia_difference.push_back((from.inertia_com - to.inertia_com).norm() / to.inertia_com.norm());
  }
  // The start is the original when its parameters are (a fit may land on the original exactly).
  start.original_in_design_space =
      feasible(p, start.x) && *std::max_element(start.link_distance.begin(), start.link_distance.end()) <= kSameDesign;
  return start;
}

}  // namespace cfw
