// Pinning the design directions that change no reaction (reduction.hpp).
#include "memory.hpp"
#include "reduction.hpp"

#include <cfw/error.hpp>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <limits>

namespace cfw {

namespace {

// How much each direction of x changes the reactions: the quadratic form x^T M^T G M x, G the sum
// over joints and wrench rows of the mean-square Gram over phi. Its eigenvalues at round-off level
// (below kFlat of the largest) belong to directions that change nothing.
constexpr double kFlat = 1e-13;

Matrix phi_gram(const ReactionModel& reactions) {
  const Index np = reactions.variable_count();
  const std::vector<Index> all_rows{force_x, force_y, force_z, moment_x, moment_y, moment_z};
  Matrix gram = Matrix::Zero(np, np);
  for (Index j = 0; j < reactions.joint_count(); ++j)
    gram += reactions.mean_square_gram(j, all_rows).topLeftCorner(np, np);
  return gram;
}

// M^T G M, dense in the model's variables: refused (InputError) beyond the memory limit.
Eigen::SelfAdjointEigenSolver<Matrix> variable_gram_eigen(const ReactionModel& reactions, const Parametrisation& p) {
  const double nx = static_cast<double>(p.variable_count());
  require_memory(3 * nx * nx * sizeof(double), fmt::format("the insensitive directions of {} design variables", nx));
  const Matrix map = p.map;
  return Eigen::SelfAdjointEigenSolver<Matrix>(Matrix(map.transpose() * phi_gram(reactions) * map));
}

// The sensitive directions (orthonormal, variables x k) and their eigenvalues, ascending.
struct Sensitivity {
  Matrix sensitive;
  Vector eigenvalues;
  Index flat = 0;  // variables - k
};

// With more variables than phi the form has rank <= 10n: its eigenvectors of non-zero eigenvalue
// are the right singular vectors of S = R M (G = R^T R), from the small eigenproblem S S^T, in
// O(variables (10n)^2); otherwise the variables' own eigenproblem.
Sensitivity sensitivity(const ReactionModel& reactions, const Parametrisation& p) {
  const Index nx = p.variable_count(), np = reactions.variable_count();
  Sensitivity s;
  if (nx <= np) {
    const auto eigen = variable_gram_eigen(reactions, p);
    const double largest = eigen.eigenvalues().cwiseAbs().maxCoeff();
    while (s.flat < nx && eigen.eigenvalues()[s.flat] <= kFlat * largest) ++s.flat;
    s.sensitive = eigen.eigenvectors().rightCols(nx - s.flat);
    s.eigenvalues = eigen.eigenvalues().tail(nx - s.flat);
    return s;
  }
  const Eigen::SelfAdjointEigenSolver<Matrix> g(phi_gram(reactions));
  const Matrix root = g.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * g.eigenvectors().transpose();
  const Matrix scaled = root * p.map;  // np x nx
  const Eigen::SelfAdjointEigenSolver<Matrix> small(Matrix(scaled * scaled.transpose()));
  const double largest = small.eigenvalues().cwiseAbs().maxCoeff();
  Index small_flat = 0;
  while (small_flat < np && small.eigenvalues()[small_flat] <= kFlat * largest) ++small_flat;
  const Index k = np - small_flat;
  s.eigenvalues = small.eigenvalues().tail(k);
  s.sensitive = scaled.transpose() * small.eigenvectors().rightCols(k) * s.eigenvalues.cwiseSqrt().cwiseInverse().asDiagonal();
  s.flat = nx - k;
  return s;
}

}  // namespace

Matrix insensitive_directions(const ReactionModel& reactions, const Parametrisation& p) {
  const auto eigen = variable_gram_eigen(reactions, p);
  const double largest = eigen.eigenvalues().cwiseAbs().maxCoeff();
  Index flat = 0;
  while (flat < p.variable_count() && eigen.eigenvalues()[flat] <= kFlat * largest) ++flat;
  return eigen.eigenvectors().leftCols(flat);
}

std::optional<Reduction> pin_insensitive_directions(const Parametrisation& p, const ReactionModel& reactions) {
  if (!p.lower.array().isInf().all() || !p.upper.array().isInf().all()) return std::nullopt;
  const Sensitivity s = sensitivity(reactions, p);
  if (s.flat == 0) return std::nullopt;
  // The linear rows must not see the insensitive directions: each row lies in the sensitive span.
  if (p.linear.count() > 0) {
    const Matrix outside = p.linear.matrix - (p.linear.matrix * s.sensitive) * s.sensitive.transpose();
    if (outside.cwiseAbs().maxCoeff() > 1e-9 * std::max(1.0, p.linear.matrix.cwiseAbs().maxCoeff())) return std::nullopt;
  }
  // The sensitive directions, each scaled by 1/sqrt(eigenvalue): a unit step along any reduced
  // variable changes the mean-square reactions equally, which conditions the problem for
  // first-order and derivative-free solvers (SLSQP 219 -> 89 evaluations, COBYLA converges).
  const Matrix basis = s.sensitive * s.eigenvalues.cwiseSqrt().cwiseInverse().asDiagonal();
  return Reduction{basis, p.start};
}

Parametrisation reduce(const Parametrisation& p, const Reduction& r) {
  Parametrisation reduced;
  const Index nz = r.basis.cols();
  reduced.map = Matrix(p.map * r.basis).sparseView();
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
