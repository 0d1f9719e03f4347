#include <cfw/error.hpp>
#include <cfw/reactions.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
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

Matrix ReactionModel::mean_square_gram(Index joint, const std::vector<Index>& rows) const {
  const Index columns = kLinkParameters * (joint_count() - joint);
  Matrix gram = Matrix::Zero(columns, columns);
  for (const Index r : rows) gram += regressor_.row_gram(joint, r);
  const auto map = map_.bottomRows(columns);
  return map.transpose() * (gram / static_cast<double>(sample_count())) * map;
}

Matrix ReactionModel::affine_rows(Index joint, const std::vector<Index>& rows) const {
  const auto map = map_.bottomRows(kLinkParameters * (joint_count() - joint));
  return regressor_.rows(joint, rows) * map;
}

}  // namespace cfw

namespace cfw {

Matrix ReactionModel::insensitive_directions() const {
  const Index nx = variable_count();
  const std::vector<Index> all_rows{force_x, force_y, force_z, moment_x, moment_y, moment_z};
  Matrix gram = Matrix::Zero(nx, nx);
  for (Index j = 0; j < joint_count(); ++j) gram += mean_square_gram(j, all_rows).topLeftCorner(nx, nx);
  const Eigen::SelfAdjointEigenSolver<Matrix> eigen(gram);
  const double largest = eigen.eigenvalues().cwiseAbs().maxCoeff();
  Index count = 0;
  while (count < nx && eigen.eigenvalues()[count] <= 1e-13 * largest) ++count;
  return eigen.eigenvectors().leftCols(count);
}

std::optional<Reduction> pin_insensitive_directions(const Parametrisation& p, const ReactionModel& reactions) {
  if (!p.lower.array().isInf().all() || !p.upper.array().isInf().all()) return std::nullopt;
  const Matrix insensitive = reactions.insensitive_directions();
  const Index nx = p.variable_count(), k = insensitive.cols();
  if (k == 0) return std::nullopt;
  if (p.linear.count() > 0 &&
      (p.linear.matrix * insensitive).cwiseAbs().maxCoeff() > 1e-9 * std::max(1.0, p.linear.matrix.cwiseAbs().maxCoeff()))
    return std::nullopt;
  // Orthonormal complement of the insensitive directions.
  Eigen::HouseholderQR<Matrix> qr(insensitive);
  const Matrix q = qr.householderQ() * Matrix::Identity(nx, nx);
  return Reduction{q.rightCols(nx - k), p.start};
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
