// z = sum_k w_k z_k(x): a weighted sum of other objectives, created by name through the kernel's
// ObjectiveFactory (the run's plugin registry), e.g.
//   --objective sum --objective-opt terms=rms:1,torque:0.01 --objective-opt term.rms.moment=constraint
// Each term keeps its own auxiliary variables and constraints: the sum's auxiliary variables are
// the terms' in order (term k's at an offset), its constraints likewise, and value, gradient,
// Hessian, constraint Jacobian and constraint Hessian are assembled from the terms'. A sum of
// convex objectives with non-negative weights is convex.
#include "../common/reaction_terms.hpp"

#include <cfw/error.hpp>
#include <cfw/plugin.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

namespace {

using cfw::Index;
using cfw::Matrix;
using cfw::Vector;

const char* const kOwner = "objective sum";

struct TermSpec {
  std::string name;
  double weight = 1;
  cfw::OptionAssignments options;
};

std::vector<TermSpec> parse_terms(const std::string& text) {
  if (text.empty())
    throw cfw::OptionError(fmt::format("{}: option terms is required, e.g. terms=rms:1,torque:0.01", kOwner));
  std::vector<TermSpec> terms;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    const std::string entry = text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    const std::size_t colon = entry.find(':');
    TermSpec term;
    term.name = entry.substr(0, colon);
    const auto invalid = [&](const std::string& reason) {
      return cfw::OptionError(fmt::format("{}: option terms={} is invalid: {}", kOwner, text, reason));
    };
    if (term.name.empty()) throw invalid(fmt::format("entry '{}' names no objective (expected name or name:weight)", entry));
    if (colon != std::string::npos) {
      const std::string weight = entry.substr(colon + 1);
      const char* end = weight.data() + weight.size();
      const auto [stop, error] = std::from_chars(weight.data(), end, term.weight);
      const cfw::OptionRange& range = cfw::objectives::kWeightRange;  // as every weight option's
      if (weight.empty() || error != std::errc() || stop != end || !(term.weight >= range.min && term.weight <= range.max))
        throw invalid(fmt::format("weight '{}' of {} is not a number in {}", weight, term.name, cfw::to_string(range)));
    }
    for (const TermSpec& seen : terms)
      if (seen.name == term.name) throw invalid(fmt::format("{} is listed twice", term.name));
    terms.push_back(std::move(term));
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return terms;
}

class SumObjective final : public cfw::Objective {
 public:
  explicit SumObjective(const cfw::Options& options) : specs_(parse_terms(options.text("terms"))) {
    std::vector<std::string> names;
    for (const TermSpec& spec : specs_) names.push_back(spec.name);
    for (const auto& [key, value] : options.native()) {
      const std::size_t dot = key.find('.');
      const std::string name = key.substr(0, dot);
      auto found = std::find_if(specs_.begin(), specs_.end(), [&](const TermSpec& s) { return s.name == name; });
      if (dot == std::string::npos || dot + 1 == key.size())
        throw cfw::OptionError(fmt::format("{}: option term.{}={} is invalid: expected term.<objective>.<option>=value",
                                           kOwner, key, value));
      if (found == specs_.end())
        throw cfw::OptionError(fmt::format("{}: option term.{}={} names no term; the terms are {}", kOwner, key, value,
                                           fmt::join(names, ", ")));
      found->options.emplace_back(key.substr(dot + 1), value);
    }
  }

  static cfw::PluginInfo info() {
    using cfw::OptionType;
    return {cfw::PluginKind::objective,
            "sum",
            "1.0.0",
            "weighted sum of other objectives by name (their auxiliary variables and constraints combined); "
            "term.<objective>.<option>=value passes an option to a term",
            {{"terms", OptionType::text, "",
              "the terms, name:weight separated by commas (weight in [0, 1e+06], default 1), e.g. rms:1,torque:0.01; "
              "options of a term are given as term.<objective>.<option>=value, e.g. term.rms.moment=constraint",
              {}}},
            "term"};
  }

  void use_factory(const cfw::ObjectiveFactory& factory) override {
    terms_.clear();
    for (const TermSpec& spec : specs_) {
      std::shared_ptr<cfw::Objective> objective = factory.create(spec.name, spec.options);
      if (!objective) throw cfw::PluginError(fmt::format("{}: the factory returned no objective {}", kOwner, spec.name));
      objective->use_factory(factory);
      if (spec.weight == 0) continue;  // created all the same, so that its options are checked
      terms_.push_back({spec.name, spec.weight, std::move(objective)});
    }
    if (terms_.empty()) throw cfw::OptionError(fmt::format("{}: every term has weight 0", kOwner));
  }

  void prepare(const cfw::ReactionModel& reactions) override {
    if (terms_.empty())
      throw cfw::Error(fmt::format("{}: use_factory() was not called before prepare(): no terms were created", kOwner));
    variables_ = reactions.variable_count();
    Index auxiliary = 0, constraints = 0;
    for (Term& term : terms_) {
      term.objective->prepare(reactions);
      term.auxiliary_offset = auxiliary;
      term.auxiliary = term.objective->auxiliary_count();
      term.constraint_offset = constraints;
      term.constraints = term.objective->constraint_bounds().count();
      auxiliary += term.auxiliary;
      constraints += term.constraints;
    }
    auxiliary_ = auxiliary;
    constraints_ = constraints;
  }

  Index auxiliary_count() const override { return auxiliary_; }
  Vector auxiliary_lower() const override {
    return gather([](const cfw::Objective& o) { return o.auxiliary_lower(); }, &Term::auxiliary);
  }
  Vector auxiliary_upper() const override {
    return gather([](const cfw::Objective& o) { return o.auxiliary_upper(); }, &Term::auxiliary);
  }
  Vector auxiliary_start(const cfw::VectorRef& model_x) const override {
    return gather([&](const cfw::Objective& o) { return o.auxiliary_start(model_x); }, &Term::auxiliary);
  }

  double value(const cfw::VectorRef& x) const override {
    double z = 0;
    for (const Term& term : terms_) z += term.weight * term.objective->value(local(x, term));
    return z;
  }

  Vector gradient(const cfw::VectorRef& x) const override {
    Vector g = Vector::Zero(x.size());
    for (const Term& term : terms_) {
      const Vector gk = term.objective->gradient(local(x, term));
      check(gk.size(), variables_ + term.auxiliary, term, "gradient");
      g.head(variables_) += term.weight * gk.head(variables_);
      g.segment(variables_ + term.auxiliary_offset, term.auxiliary) += term.weight * gk.tail(term.auxiliary);
    }
    return g;
  }

  bool has_hessian() const override {
    for (const Term& term : terms_)
      if (!term.objective->has_hessian()) return false;
    return true;
  }

  Matrix hessian(const cfw::VectorRef& x) const override {
    Matrix h = Matrix::Zero(x.size(), x.size());
    for (const Term& term : terms_) scatter(h, term.objective->hessian(local(x, term)), term, term.weight, "Hessian");
    return h;
  }

  // The terms' minorants, each scaled by its weight; none when a term has none.
  std::vector<cfw::NormTerm> certificate_terms(const cfw::VectorRef& x) const override {
    std::vector<cfw::NormTerm> all;
    for (const Term& term : terms_) {
      std::vector<cfw::NormTerm> own = term.objective->certificate_terms(local(x, term));
      if (own.empty()) return {};
      for (cfw::NormTerm& t : own) {
        t.weight *= term.weight;
        all.push_back(std::move(t));
      }
    }
    return all;
  }

  // The first term's that measures a moment (the report shows one mode: give the terms the same).
  std::optional<cfw::MomentMode> moment_mode() const override {
    for (const Term& term : terms_)
      if (const auto mode = term.objective->moment_mode()) return mode;
    return std::nullopt;
  }

  cfw::NonlinearConstraintBounds constraint_bounds() const override {
    return {gather([](const cfw::Objective& o) { return o.constraint_bounds().lower; }, &Term::constraints),
            gather([](const cfw::Objective& o) { return o.constraint_bounds().upper; }, &Term::constraints)};
  }

  Vector constraints(const cfw::VectorRef& x) const override {
    Vector c(constraints_);
    for (const Term& term : terms_) {
      if (term.constraints == 0) continue;
      const Vector ck = term.objective->constraints(local(x, term));
      check(ck.size(), term.constraints, term, "constraints");
      c.segment(term.constraint_offset, term.constraints) = ck;
    }
    return c;
  }

  Matrix constraint_jacobian(const cfw::VectorRef& x) const override {
    Matrix jacobian = Matrix::Zero(constraints_, x.size());
    for (const Term& term : terms_) {
      if (term.constraints == 0) continue;
      const Matrix jk = term.objective->constraint_jacobian(local(x, term));
      check(jk.rows(), term.constraints, term, "constraint Jacobian rows");
      check(jk.cols(), variables_ + term.auxiliary, term, "constraint Jacobian columns");
      auto rows = jacobian.middleRows(term.constraint_offset, term.constraints);
      rows.leftCols(variables_) = jk.leftCols(variables_);
      rows.middleCols(variables_ + term.auxiliary_offset, term.auxiliary) = jk.rightCols(term.auxiliary);
    }
    return jacobian;
  }

  // Sparse when a term's is (e.g. max's epigraph rows): the terms' patterns, columns moved to the
  // sum's auxiliary offsets (a term without one gives every entry: still a fixed pattern).
  bool has_sparse_jacobian() const override {
    for (const Term& term : terms_)
      if (term.constraints > 0 && term.objective->has_sparse_jacobian()) return true;
    return false;
  }
  cfw::SparseRowMatrix sparse_constraint_jacobian(const cfw::VectorRef& x) const override {
    std::vector<int> outer{0}, inner;
    std::vector<double> values;
    for (const Term& term : terms_) {
      if (term.constraints == 0) continue;
      cfw::SparseRowMatrix jk = term.objective->sparse_constraint_jacobian(local(x, term));
      jk.makeCompressed();
      check(jk.rows(), term.constraints, term, "sparse constraint Jacobian rows");
      check(jk.cols(), variables_ + term.auxiliary, term, "sparse constraint Jacobian columns");
      for (Index r = 0; r < jk.outerSize(); ++r) {
        for (cfw::SparseRowMatrix::InnerIterator it(jk, r); it; ++it) {
          const Index c = it.col();
          inner.push_back(static_cast<int>(c < variables_ ? c : c + term.auxiliary_offset));
          values.push_back(it.value());
        }
        outer.push_back(static_cast<int>(inner.size()));
      }
    }
    return Eigen::Map<const cfw::SparseRowMatrix>(constraints_, x.size(), static_cast<Index>(inner.size()), outer.data(),
                                                  inner.data(), values.data());
  }

  Matrix constraint_hessian(const cfw::VectorRef& x, const cfw::VectorRef& multipliers) const override {
    Matrix h = Matrix::Zero(x.size(), x.size());
    for (const Term& term : terms_) {
      if (term.constraints == 0) continue;
      scatter(h, term.objective->constraint_hessian(local(x, term), multipliers.segment(term.constraint_offset, term.constraints)),
              term, 1.0, "constraint Hessian");
    }
    return h;
  }

 private:
  struct Term {
    std::string name;
    double weight;
    std::shared_ptr<cfw::Objective> objective;
    Index auxiliary_offset = 0, auxiliary = 0, constraint_offset = 0, constraints = 0;
  };

  // Term k sees the model's variables followed by its own auxiliary ones.
  Vector local(const cfw::VectorRef& x, const Term& term) const {
    Vector xk(variables_ + term.auxiliary);
    xk << x.head(variables_), x.segment(variables_ + term.auxiliary_offset, term.auxiliary);
    return xk;
  }

  void scatter(Matrix& h, const Matrix& hk, const Term& term, double weight, const char* what) const {
    const Index n = variables_, a = term.auxiliary, o = n + term.auxiliary_offset;
    check(hk.rows(), n + a, term, what);
    check(hk.cols(), n + a, term, what);
    h.topLeftCorner(n, n) += weight * hk.topLeftCorner(n, n);
    h.block(0, o, n, a) += weight * hk.topRightCorner(n, a);
    h.block(o, 0, a, n) += weight * hk.bottomLeftCorner(a, n);
    h.block(o, o, a, a) += weight * hk.bottomRightCorner(a, a);
  }

  template <class Part>
  Vector gather(Part part, Index Term::*count) const {
    Index total = 0;
    for (const Term& term : terms_) total += term.*count;
    Vector v(total);
    Index at = 0;
    for (const Term& term : terms_) {
      const Vector piece = part(*term.objective);
      check(piece.size(), term.*count, term, "auxiliary or constraint bounds");
      v.segment(at, term.*count) = piece;
      at += term.*count;
    }
    return v;
  }

  static void check(Index got, Index expected, const Term& term, const char* what) {
    if (got != expected)
      throw cfw::PluginError(fmt::format("{}: term {} returned {} of size {}, expected {}", kOwner, term.name, what, got, expected));
  }

  std::vector<TermSpec> specs_;
  std::vector<Term> terms_;
  Index variables_ = 0, auxiliary_ = 0, constraints_ = 0;
};

}  // namespace

CFW_EXPORT_OBJECTIVE(SumObjective)
