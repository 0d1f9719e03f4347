#include "memory.hpp"

#include <cfw/error.hpp>
#include <cfw/reactions.hpp>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <limits>

namespace cfw {

ReactionModel::ReactionModel(const Regressor& regressor, const Parametrisation& parametrisation)
    : regressor_(regressor) {
  const Index p = regressor.parameter_count();
  if (parametrisation.map.rows() != p || parametrisation.offset.size() != p)
    throw Error(fmt::format("model map is {}x{} with offset {}, expected {} rows (10 per link)",
                            parametrisation.map.rows(), parametrisation.map.cols(), parametrisation.offset.size(), p));
  map_.resize(p, parametrisation.map.cols() + 1);
  map_ << parametrisation.map, parametrisation.offset;
}

// Objectives keep one matrix per joint and quantity (force, moment), so each request is checked
// as that many: the first one already refuses a problem too large, before anything is built.
void ReactionModel::require_terms_memory(double bytes_per_term, const std::string& what) const {
  const Index terms = 2 * joint_count();
  require_memory(static_cast<double>(terms) * bytes_per_term,
                 fmt::format("the objective's {} ({} of them, one per joint and force or moment, for {} design "
                             "variables)",
                             what, terms, variable_count()));
}

Matrix ReactionModel::mean_square_gram(Index joint, const std::vector<Index>& rows) const {
  const double size = static_cast<double>(map_.cols());
  require_terms_memory(size * size * sizeof(double), fmt::format("Gram matrices of {} x {}", map_.cols(), map_.cols()));
  const Index columns = kLinkParameters * (joint_count() - joint);
  Matrix gram = Matrix::Zero(columns, columns);
  for (const Index r : rows) gram += regressor_.row_gram(joint, r);
  const auto map = map_.bottomRows(columns);
  return map.transpose() * gram * map;
}

Matrix ReactionModel::affine_rows(Index joint, const std::vector<Index>& rows) const {
  const Index height = static_cast<Index>(rows.size()) * sample_count();
  require_terms_memory(static_cast<double>(height) * static_cast<double>(map_.cols()) * sizeof(double),
                       fmt::format("per-sample rows, {} x {} ({} rows x {} samples)", height, map_.cols(), rows.size(),
                                   sample_count()));
  const auto map = map_.bottomRows(kLinkParameters * (joint_count() - joint));
  return regressor_.rows(joint, rows) * map;
}

}  // namespace cfw

namespace cfw {

namespace {

// Eigen-decomposition of sum_joints sum_rows of the mean-square Gram over the design variables:
// how much each direction of x changes the reactions. Eigenvalues ascending; those at round-off
// level (the first `flat` ones) belong to directions that change nothing.
struct Sensitivity {
  Eigen::SelfAdjointEigenSolver<Matrix> eigen;
  Index flat = 0;
};

Sensitivity sensitivity(const ReactionModel& reactions) {
  const Index nx = reactions.variable_count();
  const std::vector<Index> all_rows{force_x, force_y, force_z, moment_x, moment_y, moment_z};
  Matrix gram = Matrix::Zero(nx, nx);
  for (Index j = 0; j < reactions.joint_count(); ++j)
    gram += reactions.mean_square_gram(j, all_rows).topLeftCorner(nx, nx);
  Sensitivity s{Eigen::SelfAdjointEigenSolver<Matrix>(gram), 0};
  const double largest = s.eigen.eigenvalues().cwiseAbs().maxCoeff();
  while (s.flat < nx && s.eigen.eigenvalues()[s.flat] <= 1e-13 * largest) ++s.flat;
  return s;
}

}  // namespace

Matrix ReactionModel::insensitive_directions() const {
  const Sensitivity s = sensitivity(*this);
  return s.eigen.eigenvectors().leftCols(s.flat);
}

std::optional<Reduction> pin_insensitive_directions(const Parametrisation& p, const ReactionModel& reactions) {
  if (!p.lower.array().isInf().all() || !p.upper.array().isInf().all()) return std::nullopt;
  const Sensitivity s = sensitivity(reactions);
  const Index nx = p.variable_count(), k = s.flat;
  if (k == 0) return std::nullopt;
  const auto insensitive = s.eigen.eigenvectors().leftCols(k);
  if (p.linear.count() > 0 &&
      (p.linear.matrix * insensitive).cwiseAbs().maxCoeff() > 1e-9 * std::max(1.0, p.linear.matrix.cwiseAbs().maxCoeff()))
    return std::nullopt;
  // The other eigenvectors, each scaled by 1/sqrt(eigenvalue): a unit step along any reduced
  // variable changes the mean-square reactions equally, which conditions the problem for
  // first-order and derivative-free solvers (SLSQP 219 -> 89 evaluations, COBYLA converges).
  const Matrix basis = s.eigen.eigenvectors().rightCols(nx - k) *
                       s.eigen.eigenvalues().tail(nx - k).cwiseSqrt().cwiseInverse().asDiagonal();
  return Reduction{basis, p.start};
}

Parametrisation reduce(const Parametrisation& p, const Reduction& r) {
  Parametrisation reduced;
  const Index nz = r.basis.cols();
  reduced.map = p.map * r.basis;
  reduced.offset = p.offset + p.map * r.origin;
  reduced.lower = Vector::Constant(nz, -std::numeric_limits<double>::infinity());
  reduced.upper = Vector::Constant(nz, std::numeric_limits<double>::infinity());
  reduced.linear.matrix = p.linear.matrix * r.basis;
  const Vector shift = p.linear.matrix * r.origin;
  reduced.linear.lower = p.linear.lower - shift;
  reduced.linear.upper = p.linear.upper - shift;
  reduced.linear.names = p.linear.names;
  reduced.start = Vector::Zero(nz);
  for (Index i = 0; i < nz; ++i) reduced.variable_names.push_back(fmt::format("z{}", i + 1));
  return reduced;
}

}  // namespace cfw
