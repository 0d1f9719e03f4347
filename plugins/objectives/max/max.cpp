// z = sum_i w_f,i max_t |f_i(t)| + w_n,i max_t |n_i(t)|: the weighted peak reactions, over every
// sample of every task (a peak is not a mean: the tasks' duty-cycle shares do not enter).
//
// max() is not differentiable, so the objective is given in epigraph form: one auxiliary peak
// variable s_j per term j (joint and quantity with a non-zero weight), the linear objective
// sum_j w_j s_j, and one smooth constraint per term and sample t,
//
//     c_jt(x, s) = |v_jt(x)|^2 / s_j - s_j <= 0,        s_j >= floor > 0,
//
// where v_jt(x) = A_jt [x; 1] is the reaction (three, or with moment=constraint two, rows) at
// sample t, affine in x. Since s_j > 0, c_jt <= 0 <=> |v_jt| <= s_j: the feasible set is exactly
// the epigraph of the peaks (cut at s_j >= floor). Why this form:
//  - |v|^2 / s is the perspective of the convex |v|^2, hence jointly convex in (v, s) for s > 0,
//    and v is affine in x: every c_jt is a convex function of (x, s). The objective and the
//    model's bounds and constraints are linear, so the problem is a convex program; it has
//    strictly feasible points (any x, s_j above its peak: Slater), so its KKT conditions are
//    necessary and sufficient, and every KKT point a solver reports is a global optimum.
//    (|v|^2 - s^2 <= 0 describes the same set with a non-convex function whose gradient vanishes
//    at v = 0, s = 0, and whose rows carry the square of the reaction's unit, N^2 against
//    (N m)^2, badly scaled; |v| - s <= 0 is convex but not differentiable at v = 0.)
//  - c_jt is C-infinity for s > 0, and on the active set (|v| = s) its gradient is
//    (2 A^T v/|v|, -2): twice that of |v| - s, so every row is scaled alike whatever the size of
//    its reaction, and sum_t lambda_jt = w_j / 2 at the optimum.
// The floor keeps s away from 0 (Ipopt relaxes bounds by ~1e-8); a peak the optimum would push
// below it stays at it, overstating z by at most w_j * floor.
//
// Exact constraint Jacobian (one row per term and sample of the working set, below; also sparse,
// each row holding the model variables that move its term and its own s_j) and constraint
// Hessian; the objective's own Hessian is zero.
//
// Screening (option screen, default true; Objective::update_working_set): the rows given to the
// solver are those of a working set of samples per term, at first every local maximum in time of
// |v_jt| at the start and its two neighbours. After each solve the kernel asks for the samples
// that exceed their peak variable, s_j (1 + 1e-9); only local maxima in time need checking
// (every sample is at most the leftmost global maximum, which is one), and each violated one is
// added with its neighbours. When none is violated the point is feasible for every sample, so the
// working set's optimum is the full problem's (up to that 1e-9). Without screening every sample's
// row is given.
#include "../common/reaction_terms.hpp"

#include <cfw/plugin.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace {

using cfw::Index;
using cfw::Matrix;
using cfw::Vector;

class MaxObjective final : public cfw::Objective {
 public:
  explicit MaxObjective(const cfw::Options& options)
      : options_(options),
        mode_(cfw::objectives::moment_mode(options)),
        floor_(options.real("floor")),
        screen_(options.boolean("screen")) {}

  static cfw::PluginInfo info() {
    using cfw::OptionType;
    return {cfw::PluginKind::objective,
            "max",
            "1.0.0",
            "weighted sum of the peak (over all samples) reaction force and moment magnitudes at every joint, "
            "in epigraph form: one peak variable per term, one smooth convex constraint per term and sample",
            {cfw::objectives::weight_option("force_weight", "peak force"),
             cfw::objectives::weight_option("moment_weight", "peak moment"),
             cfw::objectives::moment_option("full: |n| with the drive torque (the paper); constraint: the part the "
                                            "bearings carry (and the force without its component along a prismatic axis)"),
             {"floor", OptionType::real, "1e-4",
              "lower bound of every peak variable, in N or N m (the constraint |v|^2/s - s <= 0 needs s > 0); a peak "
              "the optimum would push below it stays at it",
              {}, cfw::above(0, 1e6)},
             {"screen", OptionType::boolean, "true",
              "true: give the solver the constraints of a working set of samples (each term's local maxima in time), "
              "re-solving with the samples that exceed their peak added until none does; false: every sample's",
              {}}},
            ""};
  }

  void prepare(const cfw::ReactionModel& reactions) override {
    variables_ = reactions.variable_count();
    samples_ = reactions.sample_count();
    const std::vector<cfw::objectives::ReactionTerm> reaction_terms = cfw::objectives::reaction_terms(reactions, options_);
    terms_.clear();
    weights_.resize(static_cast<Index>(reaction_terms.size()));
    for (const cfw::objectives::ReactionTerm& reaction : reaction_terms) {
      Term term{static_cast<Index>(reaction.rows.size()), reactions.affine_rows(reaction.joint, reaction.rows), {}, {}, {}};
      for (Index c = 0; c < variables_; ++c)
        if (term.affine.col(c).cwiseAbs().maxCoeff() > 0) term.columns.push_back(c);
      weights_[static_cast<Index>(terms_.size())] = reaction.weight;
      terms_.push_back(std::move(term));
    }
    screened_ = false;
    update_offsets();
  }

  // The first call restricts every term to its local maxima at x (and their neighbours); later
  // calls add the local maxima that exceed s_j (1 + kViolation), with their neighbours.
  bool update_working_set(const cfw::VectorRef& x) override {
    if (!screen_) return false;
    bool changed = !screened_;
    for (Index j = 0; j < weights_.size(); ++j) {
      Term& term = terms_[j];
      const Vector norms = squares(term.affine, term.rows, x).cwiseSqrt();
      const double limit = screened_ ? peak(x, j) * (1 + kViolation) : -1;
      std::vector<Index> samples = screened_ ? term.samples : std::vector<Index>{};
      const std::size_t before = samples.size();
      for (Index t = 0; t < samples_; ++t) {
        const bool local_maximum = (t == 0 || norms[t] > norms[t - 1]) && (t + 1 == samples_ || norms[t] >= norms[t + 1]);
        if (!local_maximum || !(norms[t] > limit)) continue;
        for (Index u = std::max<Index>(t - 1, 0); u <= std::min(t + 1, samples_ - 1); ++u) samples.push_back(u);
      }
      std::sort(samples.begin(), samples.end());
      samples.erase(std::unique(samples.begin(), samples.end()), samples.end());
      if (screened_ && samples.size() == before) continue;
      changed = true;
      term.samples = std::move(samples);
      const Index k = static_cast<Index>(term.samples.size());
      term.working.resize(term.rows * k, variables_ + 1);
      for (Index c = 0; c < term.rows; ++c)
        for (Index i = 0; i < k; ++i) term.working.row(c * k + i) = term.affine.row(c * samples_ + term.samples[i]);
    }
    screened_ = true;
    update_offsets();
    return changed;
  }

  Index auxiliary_count() const override { return weights_.size(); }
  Vector auxiliary_lower() const override { return Vector::Constant(weights_.size(), floor_); }
  Vector auxiliary_upper() const override {
    return Vector::Constant(weights_.size(), std::numeric_limits<double>::infinity());
  }
  // The peaks at the start: feasible, every term's constraint active at its peak sample.
  Vector auxiliary_start(const cfw::VectorRef& model_x) const override {
    Vector s(weights_.size());
    for (Index j = 0; j < weights_.size(); ++j)
      s[j] = std::max(std::sqrt(squares(terms_[j].affine, terms_[j].rows, model_x).maxCoeff()), floor_);
    return s;
  }

  // sum_j w_j max_t |A_jt [x; 1]| <= sum_j w_j s_j on the feasible set, equal where the peaks are
  // tight. Only the samples within a relative 1e-3 of each peak at x are given (a subset still
  // gives a minorant, and it holds every sample the certificate counts as active), over every
  // sample whatever the working set.
  std::vector<cfw::NormTerm> certificate_terms(const cfw::VectorRef& x) const override {
    std::vector<cfw::NormTerm> terms;
    for (Index j = 0; j < weights_.size(); ++j) {
      const Vector norms = squares(terms_[j].affine, terms_[j].rows, x).cwiseSqrt();
      const double peak = norms.maxCoeff();
      cfw::NormTerm term{weights_[j], {}};
      for (Index t = 0; t < samples_; ++t) {
        if (norms[t] < (1 - 1e-3) * peak) continue;
        Matrix block(terms_[j].rows, variables_ + 1);
        for (Index c = 0; c < terms_[j].rows; ++c) block.row(c) = terms_[j].affine.row(c * samples_ + t);
        term.blocks.push_back(std::move(block));
      }
      terms.push_back(std::move(term));
    }
    return terms;
  }

  double value(const cfw::VectorRef& x) const override { return weights_.dot(x.tail(weights_.size())); }

  Vector gradient(const cfw::VectorRef& x) const override {
    Vector g = Vector::Zero(x.size());
    g.tail(weights_.size()) = weights_;
    return g;
  }

  bool has_hessian() const override { return true; }
  Matrix hessian(const cfw::VectorRef& x) const override { return Matrix::Zero(x.size(), x.size()); }
  std::optional<cfw::MomentMode> moment_mode() const override { return mode_; }

  cfw::NonlinearConstraintBounds constraint_bounds() const override {
    const Index m = offsets_.back();
    return {Vector::Constant(m, -std::numeric_limits<double>::infinity()), Vector::Zero(m)};
  }

  // Row offsets_[j] + k: term j at the k-th sample of its working set.
  Vector constraints(const cfw::VectorRef& x) const override {
    Vector c(offsets_.back());
    for (Index j = 0; j < weights_.size(); ++j) {
      const double s = peak(x, j);
      c.segment(offsets_[j], set_size(j)) = squares(set_rows(j), terms_[j].rows, x).array() / s - s;
    }
    return c;
  }

  // d c / dx = 2 A_x^T v / s,  d c / ds = -|v|^2 / s^2 - 1.
  Matrix constraint_jacobian(const cfw::VectorRef& x) const override {
    Matrix jacobian = Matrix::Zero(offsets_.back(), x.size());
    for (Index j = 0; j < weights_.size(); ++j) {
      Vector ds;
      jacobian.block(offsets_[j], 0, set_size(j), variables_) = term_jacobian(j, x, ds);
      jacobian.col(variables_ + j).segment(offsets_[j], set_size(j)) = ds;
    }
    return jacobian;
  }

  // The same, sparse: term j's rows hold the model variables that move its reactions at all
  // (for an unreduced model, those of the links from its joint to the tip) and s_j alone.
  bool has_sparse_jacobian() const override { return true; }
  cfw::SparseRowMatrix sparse_constraint_jacobian(const cfw::VectorRef& x) const override {
    const Index m = offsets_.back();
    std::vector<int> outer(static_cast<std::size_t>(m) + 1, 0), inner;
    std::vector<double> values;
    Index nonzeros = 0;
    for (Index j = 0; j < weights_.size(); ++j)
      nonzeros += set_size(j) * (static_cast<Index>(terms_[j].columns.size()) + 1);
    inner.reserve(static_cast<std::size_t>(nonzeros));
    values.reserve(static_cast<std::size_t>(nonzeros));
    for (Index j = 0; j < weights_.size(); ++j) {
      Vector ds;
      const Matrix block = term_jacobian(j, x, ds);
      for (Index t = 0; t < set_size(j); ++t) {
        for (const Index c : terms_[j].columns) {
          inner.push_back(static_cast<int>(c));
          values.push_back(block(t, c));
        }
        inner.push_back(static_cast<int>(variables_ + j));
        values.push_back(ds[t]);
        outer[static_cast<std::size_t>(offsets_[j] + t) + 1] = static_cast<int>(inner.size());
      }
    }
    return Eigen::Map<const cfw::SparseRowMatrix>(m, x.size(), static_cast<Index>(inner.size()), outer.data(), inner.data(),
                                                  values.data());
  }

  // Per row: [2 A_x^T A_x / s, -2 A_x^T v / s^2; ., 2 |v|^2 / s^3], weighted by its multiplier.
  Matrix constraint_hessian(const cfw::VectorRef& x, const cfw::VectorRef& multipliers) const override {
    Matrix h = Matrix::Zero(x.size(), x.size());
    auto top = h.topLeftCorner(variables_, variables_);
    for (Index j = 0; j < weights_.size(); ++j) {
      const Index k = set_size(j);
      if (k == 0) continue;
      const auto lambda = multipliers.segment(offsets_[j], k);
      if (lambda.cwiseAbs().maxCoeff() == 0) continue;
      const double s = peak(x, j);
      const Index a = variables_ + j;
      const Vector v = values(set_rows(j), x);
      Vector cross = Vector::Zero(variables_);
      double ss = 0;
      for (Index c = 0; c < terms_[j].rows; ++c) {
        const auto rows = set_rows(j).block(c * k, 0, k, variables_);
        const auto vc = v.segment(c * k, k);
        top.noalias() += rows.transpose() * ((2 / s) * lambda).asDiagonal() * rows;
        cross.noalias() -= (2 / (s * s)) * (rows.transpose() * lambda.cwiseProduct(vc));
        ss += 2 / (s * s * s) * lambda.dot(vc.cwiseAbs2());
      }
      h.col(a).head(variables_) += cross;
      h.row(a).head(variables_) += cross.transpose();
      h(a, a) += ss;
    }
    return h;
  }

 private:
  // A relative excess over its peak variable that makes a sample join the working set.
  static constexpr double kViolation = 1e-9;

  struct Term {
    Index rows;     // wrench rows of the magnitude (3, or 2 for a constraint part)
    Matrix affine;  // (rows * N) x (variables + 1): row c*N + t is wrench row c at sample t
    std::vector<Index> columns;  // model variables with a non-zero entry in `affine`: the sparse pattern
    std::vector<Index> samples;  // the working set when screened, increasing
    Matrix working;              // affine's rows of the working set: row c*K + k is row c at samples[k]
  };

  // The peak variable of term j. Solvers stay within the bounds (Ipopt up to its bound relaxation
  // of ~1e-8, far below the floor); the guard only keeps a stray point from dividing by zero.
  double peak(const cfw::VectorRef& x, Index j) const { return std::max(x[variables_ + j], 0.5 * floor_); }

  // Term j's rows given to the solver (its working set, or every sample) and their sample count.
  const Matrix& set_rows(Index j) const { return screened_ ? terms_[j].working : terms_[j].affine; }
  Index set_size(Index j) const { return screened_ ? static_cast<Index>(terms_[j].samples.size()) : samples_; }
  void update_offsets() {
    offsets_.assign(1, 0);
    for (Index j = 0; j < weights_.size(); ++j) offsets_.push_back(offsets_.back() + set_size(j));
  }

  // Rows stacked as in Term::affine (row c*K + k: wrench row c at sample k) evaluated at x.
  Vector values(const Matrix& affine, const cfw::VectorRef& x) const {
    return affine.leftCols(variables_) * x.head(variables_) + affine.col(variables_);
  }
  // The squared magnitude at each of their K samples.
  Vector squares(const Matrix& affine, Index rows, const cfw::VectorRef& x) const {
    const Index k = affine.rows() / rows;
    const Vector v = values(affine, x);
    Vector square = Vector::Zero(k);
    for (Index c = 0; c < rows; ++c) square += v.segment(c * k, k).cwiseAbs2();
    return square;
  }

  // Term j's rows of the Jacobian over the model variables (K x variables), and in `ds` the
  // derivative of each row by s_j.
  Matrix term_jacobian(Index j, const cfw::VectorRef& x, Vector& ds) const {
    const double s = peak(x, j);
    const Index k = set_size(j);
    const Matrix& affine = set_rows(j);
    const Vector v = values(affine, x);
    Matrix block = Matrix::Zero(k, variables_);
    Vector square = Vector::Zero(k);
    for (Index c = 0; c < terms_[j].rows; ++c) {
      const auto vc = v.segment(c * k, k);
      block.noalias() += (2 / s * vc).asDiagonal() * affine.block(c * k, 0, k, variables_);
      square += vc.cwiseAbs2();
    }
    ds = -square.array() / (s * s) - 1;
    return block;
  }

  cfw::Options options_;
  cfw::MomentMode mode_;
  double floor_;
  bool screen_;
  bool screened_ = false;  // the working sets are in use (after the first update_working_set)
  Index variables_ = 0, samples_ = 0;
  std::vector<Term> terms_;
  std::vector<Index> offsets_{0};  // term j's first constraint row; the last entry is the row count
  Vector weights_;
};

}  // namespace

CFW_EXPORT_OBJECTIVE(MaxObjective)
