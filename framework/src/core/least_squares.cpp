#include <cfw/least_squares.hpp>

#include <Eigen/QR>

#include <algorithm>
#include <vector>

namespace cfw {

Vector nonnegative_least_squares(const Matrix& K, const Vector& h) {
  const Index n = K.cols();
  Vector z = Vector::Zero(n);
  std::vector<bool> passive(static_cast<std::size_t>(n), false);
  const double tolerance = 1e-13 * std::max(1.0, K.norm()) * std::max(1.0, h.norm());
  for (Index iteration = 0; iteration < 3 * n + 10; ++iteration) {
    const Vector w = K.transpose() * (h - K * z);
    Index entering = -1;
    double largest = tolerance;
    for (Index j = 0; j < n; ++j)
      if (!passive[static_cast<std::size_t>(j)] && w[j] > largest) largest = w[j], entering = j;
    if (entering < 0) break;
    passive[static_cast<std::size_t>(entering)] = true;
    for (Index inner = 0; inner < 3 * n + 10; ++inner) {
      std::vector<Index> set;
      for (Index j = 0; j < n; ++j)
        if (passive[static_cast<std::size_t>(j)]) set.push_back(j);
      Matrix columns(K.rows(), static_cast<Index>(set.size()));
      for (std::size_t k = 0; k < set.size(); ++k) columns.col(static_cast<Index>(k)) = K.col(set[k]);
      const Vector solution = columns.completeOrthogonalDecomposition().solve(h);
      if (solution.minCoeff() > 0) {
        z.setZero();
        for (std::size_t k = 0; k < set.size(); ++k) z[set[k]] = solution[static_cast<Index>(k)];
        break;
      }
      // Step from z towards the solution until a passive entry reaches zero; drop it.
      double step = 1;
      for (std::size_t k = 0; k < set.size(); ++k) {
        const double target = solution[static_cast<Index>(k)], current = z[set[k]];
        if (target <= 0) step = std::min(step, current / (current - target));
      }
      for (std::size_t k = 0; k < set.size(); ++k) {
        double& entry = z[set[k]];
        entry += step * (solution[static_cast<Index>(k)] - entry);
        if (entry <= tolerance) entry = 0, passive[static_cast<std::size_t>(set[k])] = false;
      }
    }
  }
  return z;
}

PartlyNonnegativeFit partly_nonnegative_least_squares(const Matrix& K, const Matrix& F, const Vector& h) {
  if (F.cols() == 0) return {K.cols() > 0 ? nonnegative_least_squares(K, h) : Vector(), Vector()};
  const Eigen::CompleteOrthogonalDecomposition<Matrix> free_fit(F);
  Matrix K_projected = K;
  if (K.cols() > 0) K_projected -= F * free_fit.solve(K);  // Eigen binds a null reference solving for no columns
  const Vector h_projected = h - F * free_fit.solve(h);
  PartlyNonnegativeFit fit;
  fit.nonnegative = K.cols() > 0 ? nonnegative_least_squares(K_projected, h_projected) : Vector();
  fit.free = free_fit.solve(Vector(h - K * fit.nonnegative));
  return fit;
}

}  // namespace cfw
