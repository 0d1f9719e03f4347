#include <cfw/error.hpp>
#include <cfw/reactions.hpp>

#include <fmt/format.h>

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
  const Matrix& block = regressor_.block(joint);
  const Index N = regressor_.sample_count();
  Matrix gram = Matrix::Zero(block.cols(), block.cols());
  for (const Index r : rows) gram.selfadjointView<Eigen::Lower>().rankUpdate(block.middleRows(r * N, N).transpose());
  gram = gram.selfadjointView<Eigen::Lower>();
  const auto map = map_.bottomRows(block.cols());
  return map.transpose() * (gram / static_cast<double>(N)) * map;
}

Matrix ReactionModel::affine_rows(Index joint, const std::vector<Index>& rows) const {
  const Matrix& block = regressor_.block(joint);
  const Index N = regressor_.sample_count();
  const auto map = map_.bottomRows(block.cols());
  Matrix result(static_cast<Index>(rows.size()) * N, map_.cols());
  for (std::size_t k = 0; k < rows.size(); ++k)
    result.middleRows(static_cast<Index>(k) * N, N).noalias() = block.middleRows(rows[k] * N, N) * map;
  return result;
}

}  // namespace cfw
