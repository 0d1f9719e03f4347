// z = sum over joints i, quantities q (force, moment), listed harmonics k and tasks tau of
//   w_q,i * h_k * share_tau * |c_k(v_q,i)|_tau,
// with c_k = (2/T) int_0^T v(t) e^(-2 pi i k t / T) dt over the task (T its duration, t from its
// first sample) by the trapezoid rule on the samples, and |c| the Euclidean norm of the three (or,
// with moment=constraint, two) complex components: six real numbers. Since v is affine in x, each
// c_k is too: its real and imaginary parts are a small matrix B times y = [x; 1], precomputed once
// from the per-sample rows. The objective is a non-negative sum of Euclidean norms of affine maps
// of x, hence convex; its gradient is exact, and so is its Hessian wherever no norm vanishes (a
// vanishing norm is a kink, where the term contributes the zero subgradient and no curvature).
//
// Optima of sums of norms often sit on such kinks (an amplitude the design can cancel goes to
// exactly 0), where Newton-type solvers stall (Ipopt ends in Restoration_Failed on the PUMA).
// form=epigraph gives the same problem smoothly, as max does for peaks: one auxiliary bound t_j
// per term, the linear objective sum_j w_j t_j, and one constraint per term
//   |B_j y|^2 / t_j - t_j <= 0,  t_j >= floor > 0,
// convex (the perspective of |.|^2) and C-infinity for t_j > 0, so every KKT point is a global
// optimum (see max.cpp); an amplitude below the floor is reported as the floor.
#include "../common/reaction_terms.hpp"

#include <cfw/error.hpp>
#include <cfw/plugin.hpp>

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace {

using cfw::Index;
using cfw::Matrix;
using cfw::Vector;

const char* const kOwner = "objective harmonic";

class HarmonicObjective final : public cfw::Objective {
 public:
  explicit HarmonicObjective(const cfw::Options& options)
      : options_(options),
        mode_(cfw::objectives::moment_mode(options)),
        epigraph_(options.text("form") == "epigraph"),
        floor_(options.real("floor")) {
    if (options.is_given("floor") && !epigraph_)
      throw cfw::OptionError(fmt::format("{}: option floor is only used by form=epigraph", kOwner));
    for (double k : options.real_list("harmonics")) {
      if (k != std::floor(k))
        throw cfw::OptionError(fmt::format("{}: option harmonics={} is invalid: expected whole numbers, got {}",
                                           kOwner, options.text("harmonics"), k));
      for (long seen : harmonics_)
        if (seen == static_cast<long>(k))
          throw cfw::OptionError(fmt::format("{}: option harmonics={} is invalid: harmonic {} is listed twice", kOwner,
                                             options.text("harmonics"), seen));
      harmonics_.push_back(static_cast<long>(k));
    }
  }

  static cfw::PluginInfo info() {
    using cfw::OptionType;
    return {cfw::PluginKind::objective,
            "harmonic",
            "1.0.0",
            "weighted sum of the amplitudes of listed harmonics of every joint's reaction force and moment vectors "
            "(per task, by duty-cycle share)",
            {{"harmonics", OptionType::real_list, "1,2,3",
              "harmonic numbers k (positive integers): c_k = (2/T) int v(t) exp(-2 pi i k t/T) dt over each task", {},
              cfw::at_least(1, 1e6)},
             cfw::objectives::weight_option("force_weight", "force amplitudes"),
             cfw::objectives::weight_option("moment_weight", "moment amplitudes"),
             {"harmonic_weight", OptionType::real_list, "1", "weight of each listed harmonic: one value or one per harmonic",
              {}, cfw::objectives::kWeightRange},
             cfw::objectives::moment_option("full: the moment vector with the drive torque; constraint: the part the "
                                            "bearings carry (and the force without its component along a prismatic axis)"),
             {"form", OptionType::choice, "epigraph",
              "norm: the sum of norms itself (exact gradient; Hessian where no amplitude vanishes); epigraph: one bound "
              "variable and one smooth convex constraint per amplitude, for optima where amplitudes vanish (Ipopt "
              "needs it there)",
              {"norm", "epigraph"}},
             {"floor", OptionType::real, "1e-4",
              "form=epigraph: lower bound of every amplitude's bound variable, in N or N m (the constraint "
              "|c|^2/t - t <= 0 needs t > 0)",
              {}, cfw::above(0, 1e6)}},
            ""};
  }

  void prepare(const cfw::ReactionModel& reactions) override {
    const Index size = reactions.variable_count() + 1;
    variables_ = size - 1;
    const Index K = static_cast<Index>(harmonics_.size());
    const std::vector<double> per_harmonic = options_.real_list("harmonic_weight", harmonics_.size(), "harmonic");

    // Tasks: [first, count, share]; one task of all samples without a task set.
    const cfw::Trajectory& trajectory = reactions.trajectory();
    struct Span {
      Index first, count;
      double share;
      std::string name;
    };
    std::vector<Span> spans;
    if (trajectory.tasks.empty()) {
      spans.push_back({0, trajectory.sample_count(), 1.0, "the trajectory"});
    } else {
      double total = 0;
      for (const cfw::Task& task : trajectory.tasks) total += task.weight;
      for (const cfw::Task& task : trajectory.tasks)
        spans.push_back({task.first, task.count, task.weight / total, "task '" + task.name + "'"});
    }
    // Per task and harmonic, the trapezoid weights times (2/T) e^(-2 pi i k (t - t0)/T): real and
    // imaginary parts of the row vector that maps samples to c_k.
    std::vector<std::vector<std::pair<Vector, Vector>>> kernels(spans.size());
    for (std::size_t s = 0; s < spans.size(); ++s) {
      const Span& span = spans[s];
      const Vector t = trajectory.time.segment(span.first, span.count).array() - trajectory.time[span.first];
      const double T = span.count > 1 ? t[span.count - 1] : 0.0;
      if (!(T > 0))
        throw cfw::InputError(fmt::format("{}: {} has no duration ({} sample(s)); harmonics need a time span", kOwner,
                                          span.name, span.count));
      Vector trapezoid = Vector::Zero(span.count);
      for (Index j = 0; j + 1 < span.count; ++j) {
        const double half = 0.5 * (t[j + 1] - t[j]);
        trapezoid[j] += half;
        trapezoid[j + 1] += half;
      }
      for (Index k = 0; k < K; ++k) {
        const Vector phase = (2 * std::numbers::pi * static_cast<double>(harmonics_[k]) / T) * t;
        kernels[s].emplace_back((2 / T) * trapezoid.cwiseProduct(phase.array().cos().matrix()),
                                (-2 / T) * trapezoid.cwiseProduct(phase.array().sin().matrix()));
      }
    }

    std::vector<Matrix> blocks;
    std::vector<double> weights;
    const Index N = reactions.sample_count();
    for (const cfw::objectives::ReactionTerm& term : cfw::objectives::reaction_terms(reactions, options_)) {
      const Index r = static_cast<Index>(term.rows.size());
      const Matrix affine = reactions.affine_rows(term.joint, term.rows);  // row c*N + t: rows[c] at sample t
      for (std::size_t s = 0; s < spans.size(); ++s)
        for (Index k = 0; k < K; ++k) {
          if (per_harmonic[static_cast<std::size_t>(k)] == 0) continue;
          Matrix block(2 * r, size);
          for (Index c = 0; c < r; ++c) {
            const auto samples = affine.middleRows(c * N + spans[s].first, spans[s].count);
            block.row(c) = kernels[s][k].first.transpose() * samples;
            block.row(r + c) = kernels[s][k].second.transpose() * samples;
          }
          blocks.push_back(std::move(block));
          weights.push_back(term.weight * per_harmonic[static_cast<std::size_t>(k)] * spans[s].share);
        }
    }
    Index total = 0;
    for (const Matrix& b : blocks) total += b.rows();
    maps_.resize(total, size);
    offsets_.assign(1, 0);
    for (const Matrix& b : blocks) {
      maps_.middleRows(offsets_.back(), b.rows()) = b;
      offsets_.push_back(offsets_.back() + b.rows());
    }
    weights_ = Eigen::Map<const Vector>(weights.data(), static_cast<Index>(weights.size()));
  }

  // Exactly a weighted sum of norms of affine maps of x; with form=epigraph of max(|B_j y|, floor)
  // (the bounds t are at least both wherever the constraints hold), the floor a constant block.
  std::vector<cfw::NormTerm> certificate_terms(const cfw::VectorRef&) const override {
    std::vector<cfw::NormTerm> terms;
    Matrix floor = Matrix::Zero(1, variables_ + 1);
    floor(0, variables_) = floor_;
    for (Index j = 0; j < weights_.size(); ++j) {
      terms.push_back({weights_[j], {maps_.middleRows(offsets_[j], offsets_[j + 1] - offsets_[j])}});
      if (epigraph_) terms.back().blocks.push_back(floor);
    }
    return terms;
  }

  Index auxiliary_count() const override { return epigraph_ ? weights_.size() : 0; }
  Vector auxiliary_lower() const override { return Vector::Constant(auxiliary_count(), floor_); }
  Vector auxiliary_upper() const override {
    return Vector::Constant(auxiliary_count(), std::numeric_limits<double>::infinity());
  }
  // The amplitudes at the start: feasible, every constraint active.
  Vector auxiliary_start(const cfw::VectorRef& model_x) const override {
    if (!epigraph_) return {};
    const Vector u = images(model_x);
    Vector t(weights_.size());
    for (Index j = 0; j < weights_.size(); ++j) t[j] = std::max(term(u, j).norm(), floor_);
    return t;
  }

  double value(const cfw::VectorRef& x) const override {
    if (epigraph_) return weights_.dot(x.segment(variables_, weights_.size()));
    const Vector u = images(x);
    double z = 0;
    for (Index j = 0; j < weights_.size(); ++j) z += weights_[j] * term(u, j).norm();
    return z;
  }

  Vector gradient(const cfw::VectorRef& x) const override {
    Vector g = Vector::Zero(x.size());
    if (epigraph_) {
      g.segment(variables_, weights_.size()) = weights_;
      return g;
    }
    Vector u = images(x);
    for (Index j = 0; j < weights_.size(); ++j) {
      const double norm = term(u, j).norm();
      term(u, j) *= norm > 0 ? weights_[j] / norm : 0.0;
    }
    g.head(variables_).noalias() = maps_.leftCols(variables_).transpose() * u;
    return g;
  }

  bool has_hessian() const override { return true; }
  std::optional<cfw::MomentMode> moment_mode() const override { return mode_; }

  // d^2 |B y| = (B_x^T B_x - p p^T) / |B y|, p = B_x^T (B y) / |B y|.
  Matrix hessian(const cfw::VectorRef& x) const override {
    Matrix h = Matrix::Zero(x.size(), x.size());
    if (epigraph_) return h;
    const Vector u = images(x);
    Matrix scaled = maps_.leftCols(variables_);
    Matrix directions(variables_, weights_.size());
    Vector factors(weights_.size());
    for (Index j = 0; j < weights_.size(); ++j) {
      const Index rows = offsets_[j + 1] - offsets_[j];
      const double norm = term(u, j).norm();
      factors[j] = norm > 0 ? weights_[j] / norm : 0.0;
      directions.col(j) = norm > 0 ? Vector(maps_.block(offsets_[j], 0, rows, variables_).transpose() * (term(u, j) / norm))
                                   : Vector::Zero(variables_);
      scaled.middleRows(offsets_[j], rows) *= factors[j];
    }
    auto top = h.topLeftCorner(variables_, variables_);
    top.noalias() = maps_.leftCols(variables_).transpose() * scaled;
    top.noalias() -= directions * factors.asDiagonal() * directions.transpose();
    return h;
  }

  cfw::NonlinearConstraintBounds constraint_bounds() const override {
    if (!epigraph_) return {};
    return {Vector::Constant(weights_.size(), -std::numeric_limits<double>::infinity()), Vector::Zero(weights_.size())};
  }

  // Row j: |u_j|^2 / t_j - t_j, u_j = B_j y.
  Vector constraints(const cfw::VectorRef& x) const override {
    if (!epigraph_) return {};
    const Vector u = images(x);
    Vector c(weights_.size());
    for (Index j = 0; j < weights_.size(); ++j) {
      const double t = bound(x, j);
      c[j] = term(u, j).squaredNorm() / t - t;
    }
    return c;
  }

  Matrix constraint_jacobian(const cfw::VectorRef& x) const override {
    if (!epigraph_) return Matrix(0, x.size());
    const Vector u = images(x);
    Matrix jacobian = Matrix::Zero(weights_.size(), x.size());
    for (Index j = 0; j < weights_.size(); ++j) {
      const double t = bound(x, j);
      const Index rows = offsets_[j + 1] - offsets_[j];
      jacobian.row(j).head(variables_) = (2 / t) * (maps_.block(offsets_[j], 0, rows, variables_).transpose() * term(u, j));
      jacobian(j, variables_ + j) = -term(u, j).squaredNorm() / (t * t) - 1;
    }
    return jacobian;
  }

  // Per row: [2 B_x^T B_x / t, -2 B_x^T u / t^2; ., 2 |u|^2 / t^3], weighted by its multiplier.
  Matrix constraint_hessian(const cfw::VectorRef& x, const cfw::VectorRef& multipliers) const override {
    Matrix h = Matrix::Zero(x.size(), x.size());
    if (!epigraph_) return h;
    const Vector u = images(x);
    Matrix scaled = maps_.leftCols(variables_);
    for (Index j = 0; j < weights_.size(); ++j) {
      const double t = bound(x, j), lambda = multipliers[j];
      const Index rows = offsets_[j + 1] - offsets_[j], a = variables_ + j;
      const auto B = maps_.block(offsets_[j], 0, rows, variables_);
      scaled.middleRows(offsets_[j], rows) *= 2 * lambda / t;
      const Vector cross = (-2 * lambda / (t * t)) * (B.transpose() * term(u, j));
      h.col(a).head(variables_) = cross;
      h.row(a).head(variables_) = cross.transpose();
      h(a, a) = 2 * lambda * term(u, j).squaredNorm() / (t * t * t);
    }
    h.topLeftCorner(variables_, variables_).noalias() = maps_.leftCols(variables_).transpose() * scaled;
    return h;
  }

 private:
  Vector images(const cfw::VectorRef& x) const {
    Vector y(variables_ + 1);
    y << x.head(variables_), 1.0;
    return maps_ * y;
  }
  // Solvers stay within the bounds (Ipopt up to ~1e-8, far below the floor); the guard only keeps a
  // stray point from dividing by zero.
  double bound(const cfw::VectorRef& x, Index j) const { return std::max(x[variables_ + j], 0.5 * floor_); }
  Eigen::VectorBlock<Vector> term(Vector& u, Index j) const { return u.segment(offsets_[j], offsets_[j + 1] - offsets_[j]); }
  Eigen::VectorBlock<const Vector> term(const Vector& u, Index j) const { return u.segment(offsets_[j], offsets_[j + 1] - offsets_[j]); }

  cfw::Options options_;
  std::vector<long> harmonics_;
  cfw::MomentMode mode_;
  bool epigraph_;
  double floor_;
  Index variables_ = 0;
  Matrix maps_;                 // every term's [Re c; Im c] rows as maps of y = [x; 1], stacked
  std::vector<Index> offsets_;  // term j owns rows offsets_[j] .. offsets_[j+1]-1
  Vector weights_;              // w_q,i * h_k * share_tau per term
};

}  // namespace

CFW_EXPORT_OBJECTIVE(HarmonicObjective)
