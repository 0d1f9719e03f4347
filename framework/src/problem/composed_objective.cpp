// The composition of an objective over the inertial parameters with a model's map (composed_objective.hpp).
#include "composed_objective.hpp"
#include "memory.hpp"

#include <cfw/error.hpp>
#include <cfw/objective.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace cfw {

ComposedObjective::ComposedObjective(Objective& inner, const Parametrisation& p, std::string plugin)
    : inner_(inner), map_(p.map), offset_(p.offset), plugin_(std::move(plugin)) {
  if (offset_.size() != map_.rows() || map_.rows() % kLinkParameters != 0)
    throw Error(fmt::format("model map is {}x{} with offset {}: expected 10 rows per link", map_.rows(), map_.cols(),
                            offset_.size()));
  map_.makeCompressed();
  runs_ = link_columns(map_);
}

std::vector<ComposedObjective::LinkColumns> ComposedObjective::link_columns(const SparseMatrix& map) {
  // Dense storage pays when most of its entries are non-zeros (every point and voxel column has
  // all 10); a map of sparse columns keeps the sparse products.
  if (2 * map.nonZeros() < kLinkParameters * map.cols()) return {};
  // The link of each column (-1: an empty column, which joins the run it falls in).
  std::vector<Index> link(static_cast<std::size_t>(map.cols()), -1);
  for (Index c = 0; c < map.outerSize(); ++c)
    for (SparseMatrix::InnerIterator it(map, c); it; ++it) {
      Index& l = link[static_cast<std::size_t>(c)];
      if (l >= 0 && l != it.row() / kLinkParameters) return {};  // the column moves two links
      l = it.row() / kLinkParameters;
    }
  std::vector<LinkColumns> runs;
  Index first = 0;
  while (first < map.cols()) {
    Index end = first, run_link = -1;
    for (; end < map.cols(); ++end) {
      const Index l = link[static_cast<std::size_t>(end)];
      if (l < 0) continue;
      if (run_link >= 0 && l != run_link) break;
      run_link = l;
    }
    LinkColumns run{std::max<Index>(run_link, 0), first, {}};
    run.values.setZero(kLinkParameters, end - first);
    for (Index c = first; c < end; ++c)
      for (SparseMatrix::InnerIterator it(map, c); it; ++it)
        run.values(it.row() - kLinkParameters * run.link, c - first) = it.value();
    runs.push_back(std::move(run));
    first = end;
  }
  return runs;
}

Vector ComposedObjective::map_times(const VectorRef& x) const {
  if (runs_.empty()) return map_ * x;
  Vector phi = Vector::Zero(map_.rows());
  for (const LinkColumns& run : runs_)
    phi.segment<kLinkParameters>(kLinkParameters * run.link).noalias() +=
        run.values * x.segment(run.first, run.values.cols());
  return phi;
}

const Vector& ComposedObjective::parameters(const VectorRef& x) const {
  // Compared bitwise (cheaper than by value; -0.0 and 0.0 then count as two points).
  const auto bytes = static_cast<std::size_t>(x.size()) * sizeof(double);
  const bool same = cached_x_.size() == x.size() && (bytes == 0 || std::memcmp(cached_x_.data(), x.data(), bytes) == 0);
  if (!same) {
    cached_phi_ = map_times(x) + offset_;
    cached_x_ = x;
  }
  return cached_phi_;
}

void ComposedObjective::map_transpose_times(const VectorRef& g, Eigen::Ref<Vector> result) const {
  if (runs_.empty()) {
    result.noalias() = map_.transpose() * g;
    return;
  }
  for (const LinkColumns& run : runs_)
    result.segment(run.first, run.values.cols()).noalias() =
        run.values.transpose() * g.segment<kLinkParameters>(kLinkParameters * run.link);
}

std::string ComposedObjective::entry_name(Index entry) const {
  static const char* const names[kLinkParameters] = {"m", "mx", "my", "mz", "Ixx", "Iyy", "Izz", "Ixy", "Iyz", "Ixz"};
  if (entry >= parameter_count()) return fmt::format("auxiliary {}", entry - parameter_count());
  return fmt::format("link {} {}", entry / kLinkParameters + 1, names[entry % kLinkParameters]);
}

namespace {
std::string non_finite(double value) { return std::isnan(value) ? "NaN" : value > 0 ? "inf" : "-inf"; }
}  // namespace

void ComposedObjective::check(const char* call, const Eigen::Ref<const Matrix>& result, Index rows, Index cols,
                              bool constraint_rows) const {
  if (result.rows() != rows || result.cols() != cols)
    throw PluginError(cols == 1 ? fmt::format("{}: {} returned {} entries, expected {} (inertial parameters, then "
                                              "auxiliaries)",
                                              plugin_, call, result.size(), rows)
                                : fmt::format("{}: {} returned a {}x{} matrix, expected {}x{} (over the inertial "
                                              "parameters, then auxiliaries)",
                                              plugin_, call, result.rows(), result.cols(), rows, cols));
  for (Index c = 0; c < cols; ++c)
    for (Index r = 0; r < rows; ++r) {
      if (std::isfinite(result(r, c))) continue;
      const std::string row = constraint_rows ? fmt::format("constraint {}", r) : entry_name(r);
      throw PluginError(cols == 1 ? fmt::format("{}: {} returned {} at entry {} ({})", plugin_, call,
                                                non_finite(result(r, c)), r, row)
                                  : fmt::format("{}: {} returned {} at entry ({}, {}) ({}, {})", plugin_, call,
                                                non_finite(result(r, c)), r, c, row, entry_name(c)));
    }
}

void ComposedObjective::check(const char* call, const SparseRowMatrix& result, Index rows, Index cols) const {
  if (result.rows() != rows || result.cols() != cols)
    throw PluginError(fmt::format("{}: {} returned a {}x{} matrix, expected {}x{} (over the inertial parameters, then "
                                  "auxiliaries)",
                                  plugin_, call, result.rows(), result.cols(), rows, cols));
  for (Index r = 0; r < result.outerSize(); ++r)
    for (SparseRowMatrix::InnerIterator it(result, r); it; ++it)
      if (!std::isfinite(it.value()))
        throw PluginError(fmt::format("{}: {} returned {} at entry ({}, {}) (constraint {}, {})", plugin_, call,
                                      non_finite(it.value()), r, it.col(), r, entry_name(it.col())));
}

Vector ComposedObjective::lift(const VectorRef& x) const {
  const Index nx = model_variable_count(), auxiliaries = x.size() - nx;
  Vector v(parameter_count() + auxiliaries);
  v.head(parameter_count()) = parameters(x.head(nx));
  v.tail(auxiliaries) = x.tail(auxiliaries);
  return v;
}

Vector ComposedObjective::auxiliary_start(const VectorRef& model_x) const {
  return inner_.auxiliary_start(parameters(model_x));
}

Vector ComposedObjective::gradient(const VectorRef& x) const {
  const Vector g = lifted_gradient(lift(x));
  const Index nx = model_variable_count(), auxiliaries = x.size() - nx;
  Vector result(x.size());
  map_transpose_times(g.head(parameter_count()), result.head(nx));
  result.tail(auxiliaries) = g.tail(auxiliaries);
  return result;
}

SparseMatrix ComposedObjective::lifting(Index auxiliaries) const {
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<std::size_t>(map_.nonZeros() + auxiliaries));
  for (Index c = 0; c < map_.outerSize(); ++c)
    for (SparseMatrix::InnerIterator it(map_, c); it; ++it) entries.emplace_back(it.row(), c, it.value());
  for (Index a = 0; a < auxiliaries; ++a) entries.emplace_back(parameter_count() + a, model_variable_count() + a, 1.0);
  SparseMatrix lifting(parameter_count() + auxiliaries, model_variable_count() + auxiliaries);
  lifting.setFromTriplets(entries.begin(), entries.end());
  return lifting;
}

Matrix ComposedObjective::composed_hessian(const Matrix& hessian, Index auxiliaries) const {
  const double n = static_cast<double>(model_variable_count() + auxiliaries);
  require_memory(2 * n * n * sizeof(double),
                 fmt::format("a dense Hessian over {} design variables (a solver that takes the lifted form, ipopt, "
                             "needs none)",
                             n));
  const SparseMatrix l = lifting(auxiliaries);
  const Matrix hl = hessian * l;
  return l.transpose() * hl;
}

Vector ComposedObjective::lifted_gradient(const VectorRef& v) const {
  Vector g = inner_.gradient(v);
  check("gradient", g, v.size(), 1, false);
  return g;
}

Matrix ComposedObjective::lifted_hessian(const VectorRef& v) const {
  Matrix h = inner_.hessian(v);
  check("hessian", h, v.size(), v.size(), false);
  return h;
}

Matrix ComposedObjective::lifted_constraint_hessian(const VectorRef& v, const VectorRef& multipliers) const {
  Matrix h = inner_.constraint_hessian(v, multipliers);
  check("constraint_hessian", h, v.size(), v.size(), false);
  return h;
}

SparseRowMatrix ComposedObjective::lifted_sparse_jacobian(const VectorRef& v) const {
  SparseRowMatrix j = inner_.sparse_constraint_jacobian(v);
  j.makeCompressed();
  check("sparse_constraint_jacobian", j, j.rows(), v.size());
  return j;
}

Matrix ComposedObjective::hessian(const VectorRef& x) const {
  return composed_hessian(lifted_hessian(lift(x)), x.size() - model_variable_count());
}

Matrix ComposedObjective::constraint_hessian(const VectorRef& x, const VectorRef& multipliers) const {
  return composed_hessian(lifted_constraint_hessian(lift(x), multipliers), x.size() - model_variable_count());
}

Matrix ComposedObjective::constraint_jacobian(const VectorRef& x) const {
  const Vector v = lift(x);
  const Matrix j = inner_.constraint_jacobian(v);
  check("constraint_jacobian", j, j.rows(), v.size(), true);
  return j * lifting(x.size() - model_variable_count());
}

SparseRowMatrix ComposedObjective::sparse_constraint_jacobian(const VectorRef& x) const {
  const SparseRowMatrix j = lifted_sparse_jacobian(lift(x));
  // A product of fixed patterns keeps a fixed pattern (no pruning of entries that happen to be 0).
  return SparseRowMatrix(j * lifting(x.size() - model_variable_count()));
}

// Each block [B b] over [phi; 1] becomes [B map, B offset + b] over [x; 1]: dense in x.
std::vector<NormTerm> ComposedObjective::certificate_terms(const VectorRef& x) const {
  std::vector<NormTerm> terms = inner_.certificate_terms(lift(x));
  const Index np = parameter_count(), nx = model_variable_count();
  double rows = 0;
  for (const NormTerm& term : terms)
    for (const Matrix& block : term.blocks) rows += static_cast<double>(block.rows());
  require_memory(rows * static_cast<double>(nx + 1) * sizeof(double),
                 fmt::format("the certificate's {} minorant rows over {} design variables", rows, nx));
  for (NormTerm& term : terms)
    for (Matrix& block : term.blocks) {
      if (block.cols() != np + 1) continue;  // the certificate refuses it, naming its size
      Matrix composed(block.rows(), nx + 1);
      composed.leftCols(nx) = block.leftCols(np) * map_;
      composed.col(nx) = block.leftCols(np) * offset_ + block.col(np);
      block = std::move(composed);
    }
  return terms;
}

}  // namespace cfw
