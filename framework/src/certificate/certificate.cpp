// The certificate. Why the bound is valid (weak duality): let f >= sum_k w_k max_j |M_kj y| on
// the feasible set, y = [x; 1], M = [B b] (Objective::certificate_terms: for an epigraph form
// the auxiliary bounds are at least the norms wherever its constraints hold, and a subset of a
// peak's blocks still gives a minorant), and let the problem's bounds and linear rows be
// c^T x <= beta. For any u_kj with sum_j |u_kj| <= w_k and nu >= 0, Cauchy-Schwarz gives, at
// every feasible x,
//   f(x) >= sum_kj u_kj^T (B_kj x + b_kj) = E^T x - sum_c nu_c c^T x + sum_kj u_kj^T b_kj,
//   E = sum_kj B_kj^T u_kj + sum_c nu_c c,
// and -nu_c c^T x >= -nu_c beta_c. Where E_i > 0 and x_i has a finite lower bound, E_i x_i >=
// E_i lower_i (an upper bound where E_i < 0): so if every E_i left over is zero (up to round-off,
// kRoundOff), min f >= sum u^T b - sum nu beta + sum_i E_i limit_i, whatever u and nu are: the
// dual point only decides how good the bound is, never whether it holds. Scaling u, nu and E by
// 1/s keeps all of this (it is homogeneous), which is how u is brought into its budgets. The
// bound is of the objective's value, so the gap is taken against the value reported at x.
//
// The dual point is built at the returned x (and at polished copies of it: polish()), several
// ways, the best bound counting: u from the unit directions of the active norms
// (and weights of a peak's active blocks), any u in its budget for a term at a kink (a zero or
// negligible norm, whose subdifferential is the whole ball), and nu, fitted to stationarity by
// least squares; then a least-norm correction of u that makes the dual equality hold (solved
// with CHOLMOD; tangential to the active directions, so that it costs only second order), then
// the scaling into the norm budgets.
#include "composed_objective.hpp"
#include "memory.hpp"

#include <cfw/certificate.hpp>
#include <cfw/error.hpp>
#include <cfw/least_squares.hpp>

#include <Eigen/CholmodSupport>
#include <Eigen/QR>
#include <Eigen/SparseCore>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace cfw {

namespace {

// A block of the minorant that enters the dual point: an active sample of a peak, a norm, or a
// block of a term at a kink.
struct ActiveBlock {
  Index term;
  const Matrix* map;
  Vector direction;  // M y / |M y|, or zero where the norm is zero
  enum Kind { single, peak, kink } kind;  // alpha = 1; alpha >= 0 of the term's peak; u free
};

// A constraint c^T x <= beta of the problem that holds with (near) equality at the point.
struct ActiveConstraint {
  Vector normal;
  double bound;
  Index row = -1;  // the problem's linear row it is (side included in normal), -1 for a bound
};

// Which blocks the dual point is built on (at_kink, active_block below); at a kink the term's
// dual may be anything in its budget.
struct Tolerances {
  double activity, kink;
};

// A term is at a kink when its share of the objective is negligible (`share` of max(1, |z|)), and
// a block of a term is active when within a relative `activity` of the term's peak.
bool at_kink(double weight, double peak, double objective, double share) {
  return weight * peak <= share * std::max(1.0, std::abs(objective));
}
bool active_block(double norm, double peak, double activity) { return norm >= peak - activity * peak; }

// One dual point and its bound (see the comment at the top).
struct DualPoint {
  double bound = -std::numeric_limits<double>::infinity();
  double residual = std::numeric_limits<double>::infinity();  // dual equality left, relative
  double stationarity = 0, complementarity = 0;
};

// Dual residual left after the correction that still counts as round-off (relative).
constexpr double kRoundOff = 1e-10;

// The larger valid bound of two dual points (a point whose dual equality is not met is none).
DualPoint better(const DualPoint& a, const DualPoint& b) {
  const bool a_valid = a.residual <= kRoundOff, b_valid = b.residual <= kRoundOff;
  if (a_valid != b_valid) return a_valid ? a : b;
  if (!a_valid) return a.residual <= b.residual ? a : b;
  return a.bound >= b.bound ? a : b;
}

// The certificate from the best dual point found, with the KKT residuals of `at_point`; `why` says
// what a dual residual above round-off means for this form.
Certificate with_bound(Certificate c, const DualPoint& at_point, const DualPoint& best, const char* why) {
  c.stationarity = at_point.stationarity;
  c.complementarity = at_point.complementarity;
  c.dual_residual = best.residual;
  if (!(best.residual <= kRoundOff)) {
    c.reason = fmt::format("no dual-feasible point near this one (dual residual {:.1e}: {})", c.dual_residual, why);
    return c;
  }
  c.lower_bound = best.bound;
  c.gap = (c.objective - c.lower_bound) / std::max(1.0, std::abs(c.objective));
  c.available = true;
  return c;
}

double block_weight(const std::vector<NormTerm>& terms, const ActiveBlock& block) {
  return terms[static_cast<std::size_t>(block.term)].weight;
}

// The blocks a dual point is built on at y, and how many of them each term has (0: none).
struct ActiveBlocks {
  std::vector<ActiveBlock> blocks;
  std::vector<Index> per_term;
};

ActiveBlocks active_blocks(const std::vector<NormTerm>& terms, const std::vector<std::vector<double>>& norms,
                           const Vector& y, double objective, Tolerances tolerances) {
  ActiveBlocks active;
  active.per_term.assign(terms.size(), 0);
  for (std::size_t k = 0; k < terms.size(); ++k) {
    if (terms[k].weight == 0 || terms[k].blocks.empty()) continue;
    const double peak = *std::max_element(norms[k].begin(), norms[k].end());
    const bool kink = at_kink(terms[k].weight, peak, objective, tolerances.kink);
    const std::size_t first = active.blocks.size();
    for (std::size_t j = 0; j < norms[k].size(); ++j) {
      if (!active_block(norms[k][j], peak, tolerances.activity)) continue;
      const Matrix& map = terms[k].blocks[j];
      active.blocks.push_back({static_cast<Index>(k), &map,
                               norms[k][j] > 0 ? Vector(map * y / norms[k][j]) : Vector::Zero(map.rows()),
                               kink ? ActiveBlock::kink : ActiveBlock::peak});
    }
    active.per_term[k] = static_cast<Index>(active.blocks.size() - first);
    if (active.per_term[k] == 1 && !kink) active.blocks.back().kind = ActiveBlock::single;
  }
  return active;
}

// The stationarity fit's least-squares problem, min |K z + F v - h| over z >= 0 and v free:
// z = [alpha of the peak blocks, nu of the active constraints] (columns of K), v the free
// directions of the kink blocks (columns of F); rows: stationarity (one per model variable),
// then one sum-to-one row per peak term.
struct StationaritySystem {
  Matrix nonnegative;  // K
  Matrix free;         // F
  Vector target;       // h
  std::vector<Index> peak_blocks, kink_blocks;  // indices into the blocks, in column order
};

StationaritySystem stationarity_system(const std::vector<NormTerm>& terms, const std::vector<ActiveBlock>& blocks,
                                       const std::vector<ActiveConstraint>& active, Index m) {
  StationaritySystem s;
  Vector fixed = Vector::Zero(m);  // the single blocks' part, u = w e
  std::vector<Index> peak_terms;
  Index free_count = 0;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const ActiveBlock& block = blocks[b];
    if (block.kind == ActiveBlock::single)
      fixed += block_weight(terms, block) * (block.map->leftCols(m).transpose() * block.direction);
    if (block.kind == ActiveBlock::peak) s.peak_blocks.push_back(static_cast<Index>(b));
    if (block.kind == ActiveBlock::kink) s.kink_blocks.push_back(static_cast<Index>(b)), free_count += block.map->rows();
  }
  for (const Index b : s.peak_blocks)
    if (peak_terms.empty() || peak_terms.back() != blocks[static_cast<std::size_t>(b)].term)
      peak_terms.push_back(blocks[static_cast<std::size_t>(b)].term);
  const Index rows = m + static_cast<Index>(peak_terms.size());
  const Index peaks = static_cast<Index>(s.peak_blocks.size());
  s.nonnegative = Matrix::Zero(rows, peaks + static_cast<Index>(active.size()));
  s.free = Matrix::Zero(rows, free_count);
  s.target = Vector::Zero(rows);
  s.target.head(m) = -fixed;
  double scale = std::max(1.0, fixed.cwiseAbs().maxCoeff());
  for (Index f = 0; f < peaks; ++f) {
    const ActiveBlock& block = blocks[static_cast<std::size_t>(s.peak_blocks[static_cast<std::size_t>(f)])];
    s.nonnegative.col(f).head(m) = block_weight(terms, block) * (block.map->leftCols(m).transpose() * block.direction);
    scale = std::max(scale, s.nonnegative.col(f).head(m).cwiseAbs().maxCoeff());
  }
  for (std::size_t a = 0; a < active.size(); ++a) s.nonnegative.col(peaks + static_cast<Index>(a)).head(m) = active[a].normal;
  for (std::size_t p = 0; p < peak_terms.size(); ++p) {
    s.target[m + static_cast<Index>(p)] = scale;  // sum of the term's alphas = 1, weighted like the rest
    for (Index f = 0; f < peaks; ++f)
      if (blocks[static_cast<std::size_t>(s.peak_blocks[static_cast<std::size_t>(f)])].term == peak_terms[p])
        s.nonnegative(m + static_cast<Index>(p), f) = scale;
  }
  Index column = 0;
  for (const Index b : s.kink_blocks) {
    const ActiveBlock& block = blocks[static_cast<std::size_t>(b)];
    s.free.block(0, column, m, block.map->rows()) = block_weight(terms, block) * block.map->leftCols(m).transpose();
    column += block.map->rows();
  }
  return s;
}

// The dual point before correction, block by block: u_b = alpha w e (alpha = 1 for a single
// block), w v at a kink; and each block's share s_b of its term's budget (alpha w, or w).
struct DualStart {
  Vector u;
  std::vector<double> share;
};

DualStart dual_start(const std::vector<NormTerm>& terms, const std::vector<ActiveBlock>& blocks, const Vector& z,
                     const Vector& v) {
  Index dual_rows = 0;
  for (const ActiveBlock& block : blocks) dual_rows += block.map->rows();
  DualStart start{Vector(dual_rows), std::vector<double>(blocks.size())};
  Index at = 0, free_at = 0, next_peak = 0;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const ActiveBlock& block = blocks[b];
    const Index n = block.map->rows();
    const double weight = block_weight(terms, block);
    if (block.kind == ActiveBlock::kink) {
      start.u.segment(at, n) = weight * v.segment(free_at, n);
      start.share[b] = weight;
      free_at += n;
    } else {
      const double alpha = block.kind == ActiveBlock::peak ? z[next_peak++] : 1.0;
      start.u.segment(at, n) = alpha * weight * block.direction;
      start.share[b] = alpha * weight;
    }
    at += n;
  }
  return start;
}

// [B_b^T ...] (m x dual rows), sparse; with `tangent_shares`, the corrections' weighted,
// tangential version: delta_b = s_b^2 T_b B_b zeta, where T_b = I - e e^T keeps |u_b| = |alpha w e
// + delta_b| second order in delta_b, and s_b (the block's share of its budget) spreads it by room.
Eigen::SparseMatrix<double> stacked_maps(const std::vector<ActiveBlock>& blocks, Index m, Index dual_rows,
                                         const std::vector<double>* tangent_shares) {
  std::vector<Eigen::Triplet<double>> entries;
  Index offset = 0;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const ActiveBlock& block = blocks[b];
    const Index n = block.map->rows();
    Matrix part = block.map->leftCols(m).transpose();  // m x n
    if (tangent_shares) {
      if (block.kind != ActiveBlock::kink) part -= (part * block.direction) * block.direction.transpose();
      part *= (*tangent_shares)[b];
    }
    for (Index r = 0; r < n; ++r)
      for (Index i = 0; i < m; ++i)
        if (part(i, r) != 0) entries.emplace_back(i, offset + r, part(i, r));
    offset += n;
  }
  Eigen::SparseMatrix<double> result(m, dual_rows);
  result.setFromTriplets(entries.begin(), entries.end());
  return result;
}

// The least-norm delta = G^T zeta with Bt delta = -residual, (G G^T) zeta = -residual, for G =
// stacked_maps (plain, or tangential: then delta = S G^T zeta). Empty when the system cannot be
// factorised.
std::optional<Vector> least_norm_correction(const std::vector<ActiveBlock>& blocks, const Eigen::SparseMatrix<double>& G,
                                            const Vector& residual, const std::vector<double>* tangent_shares) {
  const Index m = G.rows();
  Eigen::SparseMatrix<double> normal = G * G.transpose();
  // A tiny shift keeps CHOLMOD going where no block moves a variable; the residual check catches it.
  const double shift = 1e-14 * std::max(1.0, normal.diagonal().cwiseAbs().maxCoeff());
  for (Index i = 0; i < m; ++i) normal.coeffRef(i, i) += shift;
  Eigen::CholmodSimplicialLLT<Eigen::SparseMatrix<double>> cholesky;  // small: no BLAS, no threads
  // A system that is not positive definite is an expected outcome here (info() says so), not
  // something CHOLMOD should print to the user's terminal.
  cholesky.cholmod().print = 0;
  cholesky.compute(normal);
  if (cholesky.info() != Eigen::Success) return std::nullopt;
  Vector delta = G.transpose() * Vector(cholesky.solve(Vector(-residual)));
  if (tangent_shares) {
    Index at = 0;
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      delta.segment(at, blocks[b].map->rows()) *= (*tangent_shares)[b];
      at += blocks[b].map->rows();
    }
  }
  return delta;
}

// The bound from the dual point u (its blocks, Bt = stacked_maps) and the active constraints'
// multipliers nu: the dual equality's remainder goes to the multipliers of finite variable
// bounds, active or not (still dual feasible, at a cost of |e_i| |bound| in the bound: the
// rigorous-bound device of Neumaier and Shcherbina); then a common scaling into the norm budgets
// sum_j |u_kj| <= w_k (the dual equality is homogeneous). `point` brings the KKT residuals.
DualPoint dual_bound(const Problem& problem, const std::vector<NormTerm>& terms, const ActiveBlocks& blocks,
                     const std::vector<ActiveConstraint>& active, const Vector& nu, const Eigen::SparseMatrix<double>& Bt,
                     const Vector& u, double relative_to, DualPoint point) {
  const Index m = Bt.rows();
  Vector equality = Bt * u;
  for (std::size_t a = 0; a < active.size(); ++a) equality += nu[static_cast<Index>(a)] * active[a].normal;
  double dual = 0;
  for (Index i = 0; i < m; ++i) {
    const double e = equality[i];
    const double limit = e > 0 ? problem.lower()[i] : problem.upper()[i];
    if (e == 0 || !std::isfinite(limit)) continue;
    dual += e * limit;  // nu = |e| on x_i >= lower (e > 0) or on x_i <= upper (e < 0)
    equality[i] = 0;
  }
  std::vector<double> used(terms.size(), 0.0);
  Index at = 0;
  for (const ActiveBlock& block : blocks.blocks) {
    const auto part = u.segment(at, block.map->rows());
    used[static_cast<std::size_t>(block.term)] += part.norm();
    dual += part.dot(block.map->col(m));
    at += block.map->rows();
  }
  for (std::size_t a = 0; a < active.size(); ++a) dual -= nu[static_cast<Index>(a)] * active[a].bound;
  double scale_down = 1;
  for (std::size_t k = 0; k < terms.size(); ++k)
    if (blocks.per_term[k] > 0) scale_down = std::max(scale_down, used[k] / terms[k].weight);
  point.bound = dual / scale_down;
  point.residual = equality.cwiseAbs().maxCoeff() / relative_to;
  return point;
}

// The dual point at y (see the comment at the top): the stationarity fit of u = w e (a term's
// single active block), u = alpha w e (alpha >= 0 summing to 1 over the active blocks of a peak),
// u = w v free (the blocks of a kink: any subgradient) and nu >= 0, by partly_nonnegative_least_squares; then the
// least-norm correction of u that makes the dual equality hold (CHOLMOD), the rest of it onto the
// multipliers of finite variable bounds, and the scaling into the budgets (dual_bound).
DualPoint build_dual_point(const Problem& problem, const std::vector<NormTerm>& terms,
                           const std::vector<std::vector<double>>& norms, const std::vector<ActiveConstraint>& active,
                           const Vector& y, double objective, Tolerances tolerances) {
  const Index m = problem.model_variable_count();
  const ActiveBlocks blocks = active_blocks(terms, norms, y, objective, tolerances);
  const StationaritySystem system = stationarity_system(terms, blocks.blocks, active, m);
  const PartlyNonnegativeFit fit = partly_nonnegative_least_squares(system.nonnegative, system.free, system.target);
  const Vector nu = fit.nonnegative.tail(static_cast<Index>(active.size()));
  const DualStart start = dual_start(terms, blocks.blocks, fit.nonnegative, fit.free);

  const Index dual_rows = start.u.size();
  const Eigen::SparseMatrix<double> Bt = stacked_maps(blocks.blocks, m, dual_rows, nullptr);
  const Vector gradient = Bt * start.u;  // of the minorant at the point, for the chosen subgradient
  Vector residual = gradient;
  DualPoint point;
  for (std::size_t a = 0; a < active.size(); ++a) {
    residual += nu[static_cast<Index>(a)] * active[a].normal;
    point.complementarity += nu[static_cast<Index>(a)] * (active[a].bound - active[a].normal.dot(y.head(m)));
  }
  const double relative_to = std::max(1.0, gradient.cwiseAbs().maxCoeff());
  point.stationarity = residual.cwiseAbs().maxCoeff() / relative_to;

  // Three valid bounds; the largest counts. A correction is needed where variables are unbounded,
  // but through weakly moving directions it can cost more than the bounds do.
  DualPoint best = dual_bound(problem, terms, blocks, active, nu, Bt, start.u, relative_to, point);
  for (const bool tangent : {true, false}) {
    const std::vector<double>* shares = tangent ? &start.share : nullptr;
    const Eigen::SparseMatrix<double> G = tangent ? stacked_maps(blocks.blocks, m, dual_rows, shares) : Bt;
    if (const std::optional<Vector> delta = least_norm_correction(blocks.blocks, G, residual, shares))
      best = better(best, dual_bound(problem, terms, blocks, active, nu, Bt, start.u + *delta, relative_to, point));
  }
  return best;
}

// The norms of every block at y.
std::vector<std::vector<double>> block_norms(const std::vector<NormTerm>& terms, const Vector& y) {
  std::vector<std::vector<double>> norms(terms.size());
  for (std::size_t k = 0; k < terms.size(); ++k)
    for (const Matrix& map : terms[k].blocks) norms[k].push_back((map * y).norm());
  return norms;
}

// A solver's point can be accurate in z (to 1e-9) but not in x where the optimum is flat, and a
// dual built from its gradient then loses more than the tolerance. So the dual is also built at
// a polished point: Newton steps on the minorant with the active constraints and the kinks
// (M y = 0) held as equalities. Where it lands does not matter to the bound's validity (the
// dual only has to be feasible); it is skipped when a term has several active blocks (a peak).
std::optional<Vector> polish(const std::vector<NormTerm>& terms, const std::vector<ActiveConstraint>& active,
                             const Vector& start, double kink_share) {
  const Index m = start.size() - 1;
  Vector y = start;
  for (int step = 0; step < 3; ++step) {
    const std::vector<std::vector<double>> norms = block_norms(terms, y);
    double objective = 0;
    for (std::size_t k = 0; k < terms.size(); ++k)
      if (!norms[k].empty()) objective += terms[k].weight * *std::max_element(norms[k].begin(), norms[k].end());
    Vector gradient = Vector::Zero(m);
    Matrix hessian = Matrix::Zero(m, m);
    std::vector<Matrix> equalities;  // rows [c^T, residual]
    for (std::size_t k = 0; k < terms.size(); ++k) {
      if (terms[k].weight == 0 || terms[k].blocks.empty()) continue;
      const double peak = *std::max_element(norms[k].begin(), norms[k].end());
      const bool kink = at_kink(terms[k].weight, peak, objective, kink_share);
      std::vector<std::size_t> on;
      for (std::size_t j = 0; j < norms[k].size(); ++j)
        if (active_block(norms[k][j], peak, 1e-6)) on.push_back(j);
      if (on.size() != 1) return std::nullopt;  // none: non-finite norms
      const Matrix& map = terms[k].blocks[on[0]];
      const auto B = map.leftCols(m);
      if (kink) {
        Matrix rows(map.rows(), m + 1);
        rows << B, -(map * y);
        equalities.push_back(rows);
        continue;
      }
      const Vector e = map * y / peak;
      const Matrix Be = B.transpose() * e;
      gradient += terms[k].weight * Be;
      hessian += terms[k].weight / peak * (B.transpose() * B - Be * Be.transpose());
    }
    for (const ActiveConstraint& a : active) {
      Matrix row(1, m + 1);
      row << a.normal.transpose(), a.bound - a.normal.dot(y.head(m));
      equalities.push_back(row);
    }
    Index count = 0;
    for (const Matrix& e : equalities) count += e.rows();
    Matrix kkt = Matrix::Zero(m + count, m + count);
    Vector rhs = Vector::Zero(m + count);
    kkt.topLeftCorner(m, m) = hessian;
    rhs.head(m) = -gradient;
    Index at = m;
    for (const Matrix& e : equalities) {
      kkt.block(at, 0, e.rows(), m) = e.leftCols(m);
      kkt.block(0, at, m, e.rows()) = e.leftCols(m).transpose();
      rhs.segment(at, e.rows()) = e.col(m);
      at += e.rows();
    }
    const Vector solution = kkt.completeOrthogonalDecomposition().solve(rhs);  // least norm: flat directions stay
    if (!solution.allFinite()) return std::nullopt;
    y.head(m) += solution.head(m);
  }
  return y;
}

// Active bounds and linear rows of the model's variables at x, as c^T x <= beta; bounds by index
// (dense unit vectors would cost variables^2 for a large model).
struct ActiveSet {
  std::vector<ActiveConstraint> rows;  // linear rows (and, for small problems, the bounds)
  std::vector<char> at_bound;          // per model variable: 0 free, -1 at its lower, +1 at its upper bound
};

ActiveSet active_set(const Problem& problem, const VectorRef& x, bool bounds_as_rows) {
  const Index m = problem.model_variable_count();
  ActiveSet set;
  set.at_bound.assign(static_cast<std::size_t>(m), 0);
  const auto near = [](double slack, double bound) { return slack <= 1e-6 * std::max(1.0, std::abs(bound)); };
  for (Index i = 0; i < m; ++i) {
    const double lower = problem.lower()[i], upper = problem.upper()[i];
    if (std::isfinite(upper) && near(upper - x[i], upper)) {
      set.at_bound[static_cast<std::size_t>(i)] = 1;
      if (bounds_as_rows) set.rows.push_back({Vector::Unit(m, i), upper});
    }
    if (std::isfinite(lower) && near(x[i] - lower, lower)) {
      set.at_bound[static_cast<std::size_t>(i)] = -1;
      if (bounds_as_rows) set.rows.push_back({-Vector::Unit(m, i), -lower});
    }
  }
  for (Index r = 0; r < problem.linear_count(); ++r) {
    const Vector row = problem.linear_matrix().row(r).head(m).transpose();
    const double ax = row.dot(x.head(m)), lower = problem.linear_lower()[r], upper = problem.linear_upper()[r];
    if (std::isfinite(upper) && near(upper - ax, upper)) set.rows.push_back({row, upper, r});
    if (std::isfinite(lower) && near(ax - lower, lower)) set.rows.push_back({-row, -lower, r});
  }
  return set;
}

// min of c t over lower <= t <= upper. A coefficient within `zero` of 0 counts as 0 against an
// infinite bound (what it leaves is returned in `residual`, the dual equality's round-off).
double box_minimum(double c, double lower, double upper, double zero, double& residual) {
  const double limit = c > 0 ? lower : upper;
  if (c == 0) return 0;
  if (std::isfinite(limit)) return c * limit;
  if (std::abs(c) <= zero) {
    residual = std::max(residual, std::abs(c));
    return 0;
  }
  return -std::numeric_limits<double>::infinity();
}

// The problem's linear rows whose support among the model variables meets no other row's:
// row_of[i] is the one such row holding variable i, or -1 (in no row, or in rows that overlap).
std::vector<Index> disjoint_rows(const Problem& problem) {
  const Index m = problem.model_variable_count();
  std::vector<Index> row_of(static_cast<std::size_t>(m), -1);
  std::vector<char> overlapping(static_cast<std::size_t>(problem.linear_count()), 0);
  for (Index r = 0; r < problem.linear_count(); ++r)
    for (Index i = 0; i < m; ++i) {
      if (problem.linear_matrix()(r, i) == 0) continue;
      Index& owner = row_of[static_cast<std::size_t>(i)];
      if (owner >= 0) overlapping[static_cast<std::size_t>(owner)] = overlapping[static_cast<std::size_t>(r)] = 1;
      else owner = r;
    }
  for (Index r = 0; r < problem.linear_count(); ++r)
    if (problem.linear_matrix().row(r).tail(problem.variable_count() - m).any()) overlapping[static_cast<std::size_t>(r)] = 1;
  for (Index& owner : row_of)
    if (owner >= 0 && overlapping[static_cast<std::size_t>(owner)]) owner = -1;
  return row_of;
}

// max over lambda of d(lambda) = sum_j min_{t in box_j} (e_j + lambda a_j) t - sigma(lambda),
// sigma = lambda upper for lambda >= 0, lambda lower below: the exact minimum of e^T t over the
// box and lower <= a^T t <= upper (LP duality for one row). Every lambda gives a valid bound
// (weak duality); d is concave and piecewise linear with its kinks at -e_j / a_j, so its maximum
// is found by bisection on the sorted kinks.
double row_minimum(const Vector& e, const Vector& a, const Vector& lower, const Vector& upper, double row_lower,
                   double row_upper, double zero, double& residual, double& multiplier) {
  const double infinity = std::numeric_limits<double>::infinity();
  // The domain [from, to] where d is finite: e_j + lambda a_j must not pull t_j to an infinite bound.
  double from = std::isfinite(row_lower) ? -infinity : 0.0, to = std::isfinite(row_upper) ? infinity : 0.0;
  std::vector<double> kinks{0.0};
  for (Index j = 0; j < e.size(); ++j) {
    const double kink = -e[j] / a[j];
    kinks.push_back(kink);
    const bool up = !std::isfinite(upper[j]), down = !std::isfinite(lower[j]);  // needs e + lambda a >= 0, <= 0
    if ((up && a[j] > 0) || (down && a[j] < 0)) from = std::max(from, kink);
    if ((up && a[j] < 0) || (down && a[j] > 0)) to = std::min(to, kink);
  }
  multiplier = 0;
  if (from > to) return -infinity;
  kinks.erase(std::remove_if(kinks.begin(), kinks.end(), [&](double k) { return k < from || k > to; }), kinks.end());
  if (std::isfinite(from)) kinks.push_back(from);
  if (std::isfinite(to)) kinks.push_back(to);
  std::sort(kinks.begin(), kinks.end());
  kinks.erase(std::unique(kinks.begin(), kinks.end()), kinks.end());
  const auto d = [&](double lambda, double& left) {
    double value = lambda >= 0 ? -lambda * row_upper : -lambda * row_lower;
    if (lambda == 0) value = 0;
    for (Index j = 0; j < e.size(); ++j) value += box_minimum(e[j] + lambda * a[j], lower[j], upper[j], zero, left);
    return value;
  };
  std::size_t low = 0, high = kinks.size() - 1;  // the maximum lies in [low, high]
  while (high > low) {
    const std::size_t mid = (low + high) / 2;
    double ignored = 0;
    if (d(kinks[mid], ignored) < d(kinks[mid + 1], ignored)) low = mid + 1;
    else high = mid;
  }
  multiplier = kinks[low];
  return d(kinks[low], residual);
}

// min of e^T x over the model variables' box and the linear rows that row_of marks (each row's
// multiplier maximised exactly, row_minimum); the other variables over their box alone. Returns
// -infinity when that minimum is unbounded (beyond `zero`, which goes to `residual`).
// `multipliers` receives each row's maximising multiplier (0 for the rest).
double linear_minimum(const Problem& problem, const std::vector<Index>& row_of, const Vector& e, double zero,
                      double& residual, Vector& multipliers) {
  multipliers = Vector::Zero(problem.linear_count());
  const Index m = problem.model_variable_count();
  std::vector<std::vector<Index>> members(static_cast<std::size_t>(problem.linear_count()));
  double total = 0;
  for (Index i = 0; i < m; ++i) {
    const Index r = row_of[static_cast<std::size_t>(i)];
    if (r >= 0) members[static_cast<std::size_t>(r)].push_back(i);
    else total += box_minimum(e[i], problem.lower()[i], problem.upper()[i], zero, residual);
  }
  for (Index r = 0; r < problem.linear_count(); ++r) {
    const std::vector<Index>& in = members[static_cast<std::size_t>(r)];
    if (in.empty()) continue;
    const auto gather = [&](const auto& from) {
      Vector part(static_cast<Index>(in.size()));
      for (std::size_t k = 0; k < in.size(); ++k) part[static_cast<Index>(k)] = from(in[k]);
      return part;
    };
    total += row_minimum(gather([&](Index i) { return e[i]; }),
                         gather([&](Index i) { return problem.linear_matrix()(r, i); }),
                         gather([&](Index i) { return problem.lower()[i]; }),
                         gather([&](Index i) { return problem.upper()[i]; }), problem.linear_lower()[r],
                         problem.linear_upper()[r], zero, residual, multipliers[r]);
  }
  return total;
}

// The dual point of a large model (more than kLargeCertificate variables), built over the
// inertial parameters: blocks B over [phi; 1] with phi = M x + o, so that B M is never formed
// (it would be dense, rows x variables). u = w e on each term's active block (alpha w e over a
// peak's active blocks, alpha and the active linear rows' nu fitted by NNLS on the stationarity
// rows of the variables not at a bound), u = 0 at a kink; the dual equality's remainder
// E = M^T sum B^T u (+ nu c of rows that overlap others) is then bounded below by the exact
// minimum of E^T x over the box and the disjoint linear rows (linear_minimum: each row's
// multiplier maximised exactly). Valid whatever u and nu are; where that minimum is unbounded
// (a variable without a finite bound that E pulls on) there is no bound.
DualPoint large_dual_point(const Problem& problem, const SparseMatrix& map, const Vector& offset,
                           const std::vector<NormTerm>& terms, const std::vector<std::vector<double>>& norms,
                           const ActiveSet& active, const std::vector<Index>& row_of, const Vector& phi_y,
                           const VectorRef& x, double objective, Tolerances tolerances) {
  const Index m = problem.model_variable_count(), np = map.rows();
  struct Block {
    Index term;
    const Matrix* map;
    Vector direction;
    bool peak;
  };
  std::vector<Block> blocks;
  std::vector<Index> peak_terms;
  for (std::size_t k = 0; k < terms.size(); ++k) {
    if (terms[k].weight == 0 || terms[k].blocks.empty()) continue;
    const double peak = *std::max_element(norms[k].begin(), norms[k].end());
    if (at_kink(terms[k].weight, peak, objective, tolerances.kink) || !(peak > 0)) continue;  // u = 0
    const std::size_t first = blocks.size();
    for (std::size_t j = 0; j < norms[k].size(); ++j)
      if (active_block(norms[k][j], peak, tolerances.activity))
        blocks.push_back({static_cast<Index>(k), &terms[k].blocks[j], terms[k].blocks[j] * phi_y / norms[k][j], false});
    if (blocks.size() - first > 1) {
      for (std::size_t b = first; b < blocks.size(); ++b) blocks[b].peak = true;
      peak_terms.push_back(static_cast<Index>(k));
    }
  }
  const auto weight = [&](const Block& b) { return terms[static_cast<std::size_t>(b.term)].weight; };
  const auto phi_part = [&](const Block& b, const Vector& u) { return Vector(b.map->leftCols(np).transpose() * u); };
  std::vector<Index> free;
  for (Index i = 0; i < m; ++i)
    if (active.at_bound[static_cast<std::size_t>(i)] == 0) free.push_back(i);
  const Index rows = static_cast<Index>(free.size() + peak_terms.size());
  std::vector<std::size_t> peak_blocks;
  Vector fixed = Vector::Zero(np);
  for (std::size_t b = 0; b < blocks.size(); ++b)
    if (blocks[b].peak) peak_blocks.push_back(b);
    else fixed += weight(blocks[b]) * phi_part(blocks[b], blocks[b].direction);
  const Index unknowns = static_cast<Index>(peak_blocks.size() + active.rows.size());
  require_memory(static_cast<double>(rows) * static_cast<double>(unknowns) * sizeof(double),
                 fmt::format("the certificate's stationarity fit ({} free variables x {} multipliers)", free.size(), unknowns));
  const auto free_rows = [&](const Vector& full) {
    Vector part(static_cast<Index>(free.size()));
    for (std::size_t r = 0; r < free.size(); ++r) part[static_cast<Index>(r)] = full[free[r]];
    return part;
  };
  const Vector fixed_x = map.transpose() * fixed;
  double scale = std::max(1.0, fixed_x.cwiseAbs().maxCoeff());
  Matrix K = Matrix::Zero(rows, unknowns);
  Vector h = Vector::Zero(rows);
  h.head(static_cast<Index>(free.size())) = -free_rows(fixed_x);
  for (std::size_t f = 0; f < peak_blocks.size(); ++f) {
    const Block& b = blocks[peak_blocks[f]];
    const Vector column = map.transpose() * (weight(b) * phi_part(b, b.direction));
    scale = std::max(scale, column.cwiseAbs().maxCoeff());
    K.col(static_cast<Index>(f)).head(static_cast<Index>(free.size())) = free_rows(column);
  }
  for (std::size_t a = 0; a < active.rows.size(); ++a)
    K.col(static_cast<Index>(peak_blocks.size() + a)).head(static_cast<Index>(free.size())) = free_rows(active.rows[a].normal);
  for (std::size_t p = 0; p < peak_terms.size(); ++p) {
    const Index row = static_cast<Index>(free.size() + p);
    h[row] = scale;
    for (std::size_t f = 0; f < peak_blocks.size(); ++f)
      if (blocks[peak_blocks[f]].term == peak_terms[p]) K(row, static_cast<Index>(f)) = scale;
  }
  const Vector z = unknowns > 0 ? nonnegative_least_squares(K, h) : Vector();

  // u, its image over phi and its constant part.
  Vector g_phi = Vector::Zero(np);
  double dual = 0;
  std::vector<double> used(terms.size(), 0.0);
  for (std::size_t b = 0, f = 0; b < blocks.size(); ++b) {
    const double alpha = blocks[b].peak ? z[static_cast<Index>(f++)] : 1.0;
    const Vector u = alpha * weight(blocks[b]) * blocks[b].direction;
    g_phi += phi_part(blocks[b], u);
    dual += u.dot(blocks[b].map->col(np));
    used[static_cast<std::size_t>(blocks[b].term)] += u.norm();
  }
  dual += g_phi.dot(offset);
  const Vector gradient = map.transpose() * g_phi;  // of the minorant at the point, over x
  // The fitted multipliers of rows that overlap others; the disjoint rows' multipliers are
  // maximised exactly below, and the KKT residuals reported use those.
  Vector equality = gradient;
  DualPoint point;
  const auto disjoint = [&](Index row) { return row >= 0 && std::find(row_of.begin(), row_of.end(), row) != row_of.end(); };
  for (std::size_t a = 0; a < active.rows.size(); ++a) {
    if (disjoint(active.rows[a].row)) continue;
    const double nu = z[static_cast<Index>(peak_blocks.size() + a)];
    point.complementarity += nu * (active.rows[a].bound - active.rows[a].normal.dot(x.head(m)));
    equality += nu * active.rows[a].normal;
    dual -= nu * active.rows[a].bound;
  }
  const double relative_to = std::max(1.0, gradient.cwiseAbs().maxCoeff());
  // The rest of the dual equality, E^T x, is bounded below by its exact minimum over the box and
  // the disjoint rows (f(x) >= f(x^) + g^T (x - x^) for the minorant's gradient g at x^, when u is
  // its gradient: the Frank-Wolfe bound), which needs no correction of u.
  double residual = 0;
  Vector row_multipliers;
  dual += linear_minimum(problem, row_of, equality, kRoundOff * relative_to, residual, row_multipliers);
  Vector kkt_equality = equality;
  for (Index r = 0; r < problem.linear_count(); ++r) {
    const double lambda = row_multipliers[r];
    if (lambda == 0) continue;
    const Vector row = problem.linear_matrix().row(r).head(m).transpose();
    kkt_equality += lambda * row;
    const double ax = row.dot(x.head(m));
    point.complementarity += lambda > 0 ? lambda * (problem.linear_upper()[r] - ax) : -lambda * (problem.linear_lower()[r] - ax);
  }
  // KKT: free variables need a zero remainder, those at a bound one of the sign its multiplier takes.
  double kkt = 0;
  for (Index i = 0; i < m; ++i) {
    const char side = active.at_bound[static_cast<std::size_t>(i)];
    kkt = std::max(kkt, side == 0 ? std::abs(kkt_equality[i]) : std::max(0.0, side * kkt_equality[i]));
  }
  point.stationarity = kkt / relative_to;
  double scale_down = 1;
  for (std::size_t k = 0; k < terms.size(); ++k)
    if (used[k] > 0) scale_down = std::max(scale_down, used[k] / terms[k].weight);
  point.bound = dual / scale_down;
  point.residual = std::isfinite(dual) ? residual / relative_to : std::numeric_limits<double>::infinity();
  return point;
}

}  // namespace

std::string Certificate::describe() const {
  if (!available) return "no certificate: " + reason;
  const std::string numbers =
      fmt::format("lower bound {:.9g}; KKT stationarity {:.1e}, complementarity {:.1e}, infeasibility {:.1e}",
                  lower_bound, stationarity, complementarity, primal_infeasibility);
  if (certified()) return fmt::format("global optimum certified to gap {:.1e} ({})", gap, numbers);
  // A slightly infeasible point can sit below the optimum, and so below the bound: gap < 0.
  if (gap < 0) return fmt::format("not certified: gap {:.1e} is negative: the point lies outside the feasible set ({})", gap, numbers);
  return fmt::format("not certified: gap {:.1e} exceeds {:.0e} ({})", gap, kCertifiedGap, numbers);
}

double minorant_value(const std::vector<NormTerm>& terms, const VectorRef& model_x) {
  Vector y(model_x.size() + 1);
  y << model_x, 1.0;
  double value = 0;
  for (const NormTerm& term : terms) {
    double peak = 0;
    for (const Matrix& block : term.blocks) peak = std::max(peak, (block * y).norm());
    value += term.weight * peak;
  }
  return value;
}

double contract_tolerance(const std::vector<NormTerm>& terms, const VectorRef& model_x, double objective) {
  Vector y(model_x.size() + 1);
  y << model_x, 1.0;
  double tolerance = kContractTolerance * std::max(1.0, std::abs(objective));
  for (const NormTerm& term : terms) {
    double peak = 0, scale = 0;
    for (const Matrix& block : term.blocks) {
      peak = std::max(peak, (block * y).norm());
      scale = std::max(scale, block.squaredNorm() * y.squaredNorm());
    }
    const double square_error = 1e-12 * scale;
    tolerance += term.weight * square_error / (peak + std::sqrt(square_error));
  }
  return tolerance;
}

void check_certificate_contract(const Certificate& c, const std::string& objective_plugin) {
  if (!c.terms_given) return;
  if (!(std::abs(c.minorant - c.objective) <= c.minorant_tolerance))
    throw PluginError(fmt::format(
        "{}: certificate_terms break their contract: at the returned point they sum to {:.12g}, the objective is "
        "{:.12g} (they must be equal there within round-off, {:.2g}, and below it everywhere); no certificate can "
        "be trusted",
        objective_plugin, c.minorant, c.objective, c.minorant_tolerance));
  if (c.available && c.primal_infeasibility <= Problem::kFeasible &&
      !(c.lower_bound <= c.objective + kCertifiedGap * std::max(1.0, std::abs(c.objective))))
    throw PluginError(fmt::format(
        "{}: certificate_terms break their contract: they bound the optimum below by {:.12g}, above the objective "
        "{:.12g} of a feasible point; the terms are not a minorant of the objective",
        objective_plugin, c.lower_bound, c.objective));
}

// The certificate of a large model (certificate.hpp, kLargeCertificate): over the inertial
// parameters, with large_dual_point.
Certificate certify_large(const Problem& problem, const ComposedObjective& objective, const VectorRef& x, Certificate c) {
  const Index np = objective.parameter_count();
  const Vector v = objective.lift(x);
  const std::vector<NormTerm> terms = objective.inner().certificate_terms(v);
  if (terms.empty()) {
    c.reason = "the objective gives no convex form to bound it with";
    return c;
  }
  c.terms_given = true;
  for (std::size_t k = 0; k < terms.size(); ++k)
    for (const Matrix& block : terms[k].blocks)
      if (block.cols() != np + 1)
        throw Error(fmt::format("certificate term {} has a block of {} columns, expected {}", k, block.cols(), np + 1));
  Vector y(np + 1);
  y << v.head(np), 1.0;
  c.minorant = minorant_value(terms, v.head(np));
  c.minorant_tolerance = contract_tolerance(terms, v.head(np), c.objective);
  const ActiveSet active = active_set(problem, x, false);
  c.active_constraints = static_cast<Index>(active.rows.size());
  for (const char side : active.at_bound) c.active_constraints += side != 0;
  const std::vector<std::vector<double>> norms = block_norms(terms, y);
  const std::vector<Index> row_of = disjoint_rows(problem);
  DualPoint best;
  for (const double activity : {1e-6, 1e-5, 1e-4, 1e-3})
    for (const double kink : {0.0, 1e-6, 1e-4})
      best = better(best, large_dual_point(problem, objective.map(), objective.offset(), terms, norms, active, row_of,
                                           y, x, c.objective, {activity, kink}));
  return with_bound(c, best, best,
                    "a variable without a finite bound on one side moves the reactions at this point");
}

namespace {

// Whether the box and the disjoint linear rows alone bound the model variables (and the problem
// has no other linear rows): then the minimum of any linear function over them is finite, so the
// exact bound of certify_large always exists and is tight near the optimum. A variable with an
// infinite side must lie in a disjoint row that stops it there: every such member pulls the row
// the same way (a_j times its free direction of one sign) and that side of the row is finite.
bool bounded_by_box_and_disjoint_rows(const Problem& problem) {
  const Index m = problem.model_variable_count();
  const std::vector<Index> row_of = disjoint_rows(problem);
  for (Index r = 0; r < problem.linear_count(); ++r)
    for (Index i = 0; i < m; ++i)
      if (problem.linear_matrix()(r, i) != 0 && row_of[static_cast<std::size_t>(i)] != r) return false;  // overlapping
  std::vector<int> pull(static_cast<std::size_t>(problem.linear_count()), 0);  // +1, -1: the side that must be finite
  for (Index i = 0; i < m; ++i) {
    const bool lower = std::isfinite(problem.lower()[i]), upper = std::isfinite(problem.upper()[i]);
    if (lower && upper) continue;
    const Index r = row_of[static_cast<std::size_t>(i)];
    if (r < 0 || (!lower && !upper)) return false;
    const int side = (problem.linear_matrix()(r, i) > 0) == lower ? 1 : -1;
    int& row_pull = pull[static_cast<std::size_t>(r)];
    if (row_pull == -side) return false;
    row_pull = side;
  }
  for (Index r = 0; r < problem.linear_count(); ++r) {
    const int side = pull[static_cast<std::size_t>(r)];
    if ((side > 0 && !std::isfinite(problem.linear_upper()[r])) || (side < 0 && !std::isfinite(problem.linear_lower()[r])))
      return false;
  }
  return true;
}

// Of two certificates at the same point (both bounds valid), the one with the larger bound.
Certificate tighter(const Certificate& a, const Certificate& b) {
  if (a.available != b.available) return a.available ? a : b;
  return a.lower_bound >= b.lower_bound ? a : b;
}

// Up to this many variables a bounded model whose exact bound does not certify also gets the
// dense construction.
constexpr Index kDenseFallback = 300;

}  // namespace

Certificate certify_dense(const Problem& problem, const Objective& objective, const VectorRef& x);

Certificate certify(const Problem& problem, const Objective& objective, const VectorRef& x) {
  const Index m = problem.model_variable_count();
  const auto* composed = dynamic_cast<const ComposedObjective*>(&objective);
  // A composed objective on a bounded box and disjoint rows (the density and non-negative point
  // models) gets the exact bound over phi at every size (no dense matrix over the variables). The
  // dense construction is kept for general rows, unbounded (signed) variables and objectives that
  // are not composed, and where the exact bound does not certify a small model: it polishes the
  // point, which kinks need (torque on the point models), and costs little there (it is cubic
  // in the variables: 892 took minutes).
  if (composed && (m > kLargeCertificate || bounded_by_box_and_disjoint_rows(problem))) {
    Certificate c;
    c.primal_infeasibility = problem.constraint_violation(x);
    c.objective = problem.objective(x);
    Certificate exact = certify_large(problem, *composed, x, c);
    if (exact.certified() || m > kDenseFallback) return exact;
    return tighter(exact, certify_dense(problem, objective, x));
  }
  return certify_dense(problem, objective, x);
}

// The dense construction (build_dual_point), in the model variables.
Certificate certify_dense(const Problem& problem, const Objective& objective, const VectorRef& x) {
  Certificate c;
  const Index m = problem.model_variable_count();
  c.primal_infeasibility = problem.constraint_violation(x);
  const std::vector<NormTerm> terms = objective.certificate_terms(x);
  // The gap is that of the objective reported, which the minorant never exceeds on the feasible set.
  c.objective = problem.objective(x);
  if (terms.empty()) {
    c.reason = "the objective gives no convex form to bound it with";
    return c;
  }
  c.terms_given = true;
  for (std::size_t k = 0; k < terms.size(); ++k)
    for (const Matrix& map : terms[k].blocks)
      if (map.cols() != m + 1) throw Error(fmt::format("certificate term {} has a block of {} columns, expected {}", k, map.cols(), m + 1));
  Vector y(m + 1);
  y << x.head(m), 1.0;
  c.minorant = minorant_value(terms, x.head(m));
  c.minorant_tolerance = contract_tolerance(terms, x.head(m), c.objective);

  // Active bounds and linear rows, as c^T x <= beta.
  const std::vector<ActiveConstraint> active = active_set(problem, x, true).rows;
  c.active_constraints = static_cast<Index>(active.size());

  // Every dual point gives a valid bound, so several are built and the best one counts: which
  // samples of a peak are active and which small terms are kinks is a judgement at a point that
  // is only near the optimum (a solver's tolerance, a peak between samples, an epigraph floor),
  // and the point itself may be polished first. The KKT residuals reported are the point's own.
  const auto best_at = [&](const Vector& point) {
    const std::vector<std::vector<double>> norms = block_norms(terms, point);
    DualPoint best;
    std::vector<std::pair<Index, Index>> tried;  // (active blocks, kink terms): the choice grows with both tolerances
    for (const double activity : {1e-6, 1e-5, 1e-4, 1e-3})
      for (const double kink : {0.0, 1e-6, 1e-4}) {
        std::pair<Index, Index> choice{0, 0};
        for (std::size_t k = 0; k < terms.size(); ++k) {
          if (terms[k].weight == 0 || terms[k].blocks.empty()) continue;
          const double peak = *std::max_element(norms[k].begin(), norms[k].end());
          choice.second += at_kink(terms[k].weight, peak, c.objective, kink);
          for (const double norm : norms[k]) choice.first += active_block(norm, peak, activity);
        }
        if (std::find(tried.begin(), tried.end(), choice) != tried.end()) continue;
        tried.push_back(choice);
        best = better(best, build_dual_point(problem, terms, norms, active, point, c.objective, {activity, kink}));
      }
    return best;
  };
  const DualPoint at_point = best_at(y);
  DualPoint best = at_point;
  for (const double kink : {1e-6, 1e-4})
    if (const std::optional<Vector> polished = polish(terms, active, y, kink)) best = better(best, best_at(*polished));
  return with_bound(c, at_point, best, "some design direction moves no reaction and no bound holds it");
}

}  // namespace cfw
