// Out-of-line destructors and defaults of the plugin interfaces (so their vtables live in libcfw).
#include <cfw/error.hpp>
#include <cfw/model.hpp>
#include <cfw/objective.hpp>
#include <cfw/plugin.hpp>
#include <cfw/solver.hpp>

namespace cfw {

Model::~Model() = default;
std::optional<DensityField> Model::density_field(const VectorRef&, Index) const { return std::nullopt; }
Objective::~Objective() = default;
ObjectiveFactory::~ObjectiveFactory() = default;
Solver::~Solver() = default;

Matrix Objective::hessian(const VectorRef&) const { throw Error("objective declares no Hessian"); }
Vector Objective::constraints(const VectorRef&) const { return {}; }
Matrix Objective::constraint_jacobian(const VectorRef& x) const { return Matrix(0, x.size()); }
SparseRowMatrix Objective::sparse_constraint_jacobian(const VectorRef& x) const {
  const Matrix dense = constraint_jacobian(x);
  std::vector<Eigen::Triplet<double>> entries;  // every entry: the pattern must not depend on x
  entries.reserve(static_cast<std::size_t>(dense.size()));
  for (Index r = 0; r < dense.rows(); ++r)
    for (Index c = 0; c < dense.cols(); ++c) entries.emplace_back(r, c, dense(r, c));
  SparseRowMatrix sparse(dense.rows(), dense.cols());
  sparse.setFromTriplets(entries.begin(), entries.end());
  return sparse;
}
Matrix Objective::constraint_hessian(const VectorRef& x, const VectorRef&) const {
  return Matrix::Zero(x.size(), x.size());
}

std::string to_string(PluginKind kind) {
  switch (kind) {
    case PluginKind::model: return "model";
    case PluginKind::objective: return "objective";
    case PluginKind::solver: return "solver";
  }
  return "unknown";
}

}  // namespace cfw
