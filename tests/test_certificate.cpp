#include "support.hpp"

#include <cfw/certificate.hpp>
#include <cfw/optimization.hpp>

#include <doctest/doctest.h>

#include <limits>

using namespace cfw;

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// max_j |x - centre_j| (one centre: a distance), with its convex form; value and gradient only.
class DistanceObjective final : public Objective {
 public:
  explicit DistanceObjective(std::vector<Vector> centres, bool give_terms = true)
      : centres_(std::move(centres)), give_terms_(give_terms) {}
  void prepare(const ReactionModel&) override {}
  double value(const VectorRef& x) const override {
    double peak = 0;
    for (const Vector& c : centres_) peak = std::max(peak, (x - c).norm());
    return peak;
  }
  Vector gradient(const VectorRef& x) const override {
    Index best = 0;
    for (Index j = 0; j < static_cast<Index>(centres_.size()); ++j)
      if ((x - centres_[j]).norm() > (x - centres_[best]).norm()) best = j;
    return (x - centres_[best]) / (x - centres_[best]).norm();
  }
  std::vector<NormTerm> certificate_terms(const VectorRef& x) const override {
    if (!give_terms_) return {};
    NormTerm term{1.0, {}};
    for (const Vector& c : centres_) {
      Matrix block(x.size(), x.size() + 1);
      block << Matrix::Identity(x.size(), x.size()), -c;  // [I, -c] [x; 1] = x - c
      term.blocks.push_back(block);
    }
    return {term};
  }

 private:
  std::vector<Vector> centres_;
  bool give_terms_;
};

Parametrisation box(const Vector& lower, const Vector& upper) {
  Parametrisation p;
  p.map = Matrix::Zero(kLinkParameters, lower.size());
  p.offset = Vector::Zero(kLinkParameters);
  p.lower = lower;
  p.upper = upper;
  p.linear.matrix = Matrix(0, lower.size());
  p.start = Vector::Zero(lower.size());
  for (Index i = 0; i < lower.size(); ++i) p.variable_names.push_back("x" + std::to_string(i));
  return p;
}

OptimizationRequest paper_problem(const std::string& solver, const OptionAssignments& model_options) {
  OptimizationRequest request = test::paper_request("sevenpoint", "rms", solver);
  request.model_options = model_options;
  return request;
}

}  // namespace

TEST_CASE("certificate: the distance from a point to a box, a closed form") {
  // min |x - a| over the unit box, a = (2, 0.5, -3): the optimum is (1, 0.5, -1), distance sqrt(5).
  const Vector a = Eigen::Vector3d(2, 0.5, -3);
  const DistanceObjective objective({a});
  const Problem problem(box(Vector::Constant(3, -1), Vector::Constant(3, 1)), objective);
  const Certificate at_optimum = certify(problem, objective, Eigen::Vector3d(1, 0.5, -1));
  REQUIRE(at_optimum.available);
  CHECK(at_optimum.certified());
  CHECK(at_optimum.lower_bound == doctest::Approx(std::sqrt(5.0)).epsilon(1e-14));
  CHECK(at_optimum.active_constraints == 2);
  CHECK(at_optimum.stationarity < 1e-14);
  // Elsewhere in the box the bound is weaker, never above the optimum.
  for (const Vector& x : {Vector(Eigen::Vector3d(0, 0, 0)), Vector(Eigen::Vector3d(1, -1, -1)), Vector(Eigen::Vector3d(0.9, 0.5, -1))}) {
    const Certificate c = certify(problem, objective, x);
    INFO(c.describe());
    REQUIRE(c.available);
    CHECK(c.lower_bound <= std::sqrt(5.0) + 1e-12);
    CHECK_FALSE(c.certified());
  }
}

TEST_CASE("certificate: a peak of norms, where the optimum balances two active blocks") {
  // min max(|x - a|, |x - b|), unbounded: the midpoint, value |a - b| / 2 = 2.5.
  const Vector a = Eigen::Vector2d(0, 0), b = Eigen::Vector2d(3, 4);
  const DistanceObjective objective({a, b, Eigen::Vector2d(1.5, 2.0)});
  const Problem problem(box(Vector::Constant(2, -kInfinity), Vector::Constant(2, kInfinity)), objective);
  const Certificate c = certify(problem, objective, Eigen::Vector2d(1.5, 2));
  INFO(c.describe());
  REQUIRE(c.available);
  CHECK(c.certified());
  CHECK(c.lower_bound == doctest::Approx(2.5).epsilon(1e-12));
  // Away from it, on an unbounded domain, a single active block cannot be made dual feasible.
  const Certificate off = certify(problem, objective, Eigen::Vector2d(1, 2));
  CHECK_FALSE(off.certified());
}

TEST_CASE("certificate: an objective without a convex form gets none, and says so") {
  const DistanceObjective objective({Vector(Eigen::Vector2d(1, 1))}, false);
  const Problem problem(box(Vector::Constant(2, -1), Vector::Constant(2, 1)), objective);
  const Certificate c = certify(problem, objective, Eigen::Vector2d(0, 0));
  CHECK_FALSE(c.available);
  CHECK(c.describe() == "no certificate: the objective gives no convex form to bound it with");
}

TEST_CASE("certificate: the paper's optimum is certified global, signed and non-negative") {
  for (const auto& options : {OptionAssignments{}, OptionAssignments{{"nonnegative", "true"}}}) {
    const OptimizationResult r = optimize(PluginRegistry(), paper_problem("ipopt", options));
    INFO(r.certificate.describe());
    REQUIRE(is_success(r.summary.status));
    CHECK(r.certificate.certified());
    CHECK(r.certificate.gap <= kCertifiedGap);
    // A valid bound: never above the optimum the solvers agree on (to their tolerance).
    CHECK(r.certificate.lower_bound <= r.optimized_objective * (1 + 1e-8));
    CHECK(r.certificate.lower_bound >= r.optimized_objective * (1 - kCertifiedGap));
  }
}

TEST_CASE("certificate: a point stopped early is not certified, and its bound stays below the optimum") {
  OptimizationRequest request = paper_problem("nlopt", {{"nonnegative", "true"}});
  request.solver_options = {{"algorithm", "slsqp"}, {"maxeval", "15"}};
  const OptimizationResult early = optimize(PluginRegistry(), request);
  INFO(early.certificate.describe());
  CHECK_FALSE(early.certificate.certified());
  CHECK(early.certificate.lower_bound <= 411.346535 * (1 + 1e-8));  // the certified optimum above
}
