#include "support.hpp"

#include <cfw/certificate.hpp>
#include <cfw/error.hpp>
#include <cfw/least_squares.hpp>
#include <cfw/optimization.hpp>
#include <cfw/reactions.hpp>
#include <cfw/registry.hpp>

#include <doctest/doctest.h>

#include <limits>
#include <numbers>
#include <random>
#include <tuple>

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

// sum_k w_k |x - centre_k|: a sum of norms, whose minimum often sits where one vanishes (a kink).
class DistanceSum final : public Objective {
 public:
  DistanceSum(std::vector<Vector> centres, std::vector<double> weights) : centres_(std::move(centres)), weights_(std::move(weights)) {}
  void prepare(const ReactionModel&) override {}
  double value(const VectorRef& x) const override {
    double z = 0;
    for (std::size_t k = 0; k < centres_.size(); ++k) z += weights_[k] * (x - centres_[k]).norm();
    return z;
  }
  Vector gradient(const VectorRef& x) const override {
    Vector g = Vector::Zero(x.size());
    for (std::size_t k = 0; k < centres_.size(); ++k)
      if ((x - centres_[k]).norm() > 0) g += weights_[k] * (x - centres_[k]) / (x - centres_[k]).norm();
    return g;
  }
  std::vector<NormTerm> certificate_terms(const VectorRef& x) const override {
    std::vector<NormTerm> terms;
    for (std::size_t k = 0; k < centres_.size(); ++k) {
      Matrix block(x.size(), x.size() + 1);
      block << Matrix::Identity(x.size(), x.size()), -centres_[k];
      terms.push_back({weights_[k], {block}});
    }
    return terms;
  }

 private:
  std::vector<Vector> centres_;
  std::vector<double> weights_;
};

Parametrisation box(const Vector& lower, const Vector& upper) {
  Parametrisation p;
  p.map = SparseMatrix(kLinkParameters, lower.size());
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

TEST_CASE("certificate: at a kink, where a norm of a sum vanishes, the subgradient in its ball gives the exact bound") {
  // min 2 |x - a| + |x - b| + 0.5 |x - c|: at x = a the other two pull with 1 + 0.5 < 2, so the
  // optimum is a itself, z = |a - b| + 0.5 |a - c|, and term 1's dual is any u with |u| <= 2.
  const Vector a = Eigen::Vector3d(1, 0, 0), b = Eigen::Vector3d(0, 2, 0), c = Eigen::Vector3d(0, 0, -1);
  const DistanceSum objective({a, b, c}, {2.0, 1.0, 0.5});
  const double optimum = (a - b).norm() + 0.5 * (a - c).norm();
  for (const double inf : {kInfinity, 5.0}) {  // unbounded, and a box that does not bind
    const Problem problem(box(Vector::Constant(3, -inf), Vector::Constant(3, inf)), objective);
    const Certificate at_kink = certify(problem, objective, a);
    INFO(at_kink.describe());
    REQUIRE(at_kink.available);
    CHECK(at_kink.certified());
    CHECK(at_kink.lower_bound == doctest::Approx(optimum).epsilon(1e-13));
    CHECK(at_kink.stationarity < 1e-14);
    // A solver's point near the kink: certified to about its distance from it.
    const Vector near = a + Vector(Eigen::Vector3d(3e-9, -2e-9, 1e-9));
    const Certificate c_near = certify(problem, objective, near);
    INFO(c_near.describe());
    CHECK(c_near.certified());
    CHECK(c_near.lower_bound <= optimum * (1 + 1e-14));
    // Away from it, the bound is weaker and never above the optimum.
    for (const Vector& x : {Vector(Eigen::Vector3d(0.9, 0.1, 0)), Vector(Eigen::Vector3d(0, 0, 0)), Vector(b)}) {
      const Certificate off = certify(problem, objective, x);
      INFO(off.describe());
      if (off.available) CHECK(off.lower_bound <= optimum * (1 + 1e-14));
      CHECK_FALSE(off.certified());
    }
  }
}

namespace {

class Factory final : public ObjectiveFactory {
 public:
  std::shared_ptr<Objective> create(const std::string& name, const OptionAssignments& options) const override {
    return PluginRegistry().create_objective(name, options);
  }
};

Trajectory coarse_trajectory() {
  return cycloidal_trajectory(std::vector<CycloidalJoint>(6, {0, std::numbers::pi, 10}), 51);
}

}  // namespace

TEST_CASE("certificate: auxiliary_start is the smallest feasible auxiliary point of every epigraph objective (the contract)") {
  const Robot robot = default_robot();
  const Regressor regressor(robot, coarse_trajectory());
  const Parametrisation p = PluginRegistry().create_model("sevenpoint", {{"nonnegative", "true"}})->parametrise(robot);
  const std::vector<std::pair<std::string, OptionAssignments>> objectives{
      {"max", {}}, {"harmonic", {}}, {"sum", {{"terms", "rms:1,max:0.1,harmonic:0.1"}}}};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 2);
  for (const auto& [name, options] : objectives) {
    auto objective = PluginRegistry().create_objective(name, options);
    objective->use_factory(Factory());
    objective = test::composed(objective, regressor, p);
    const Problem problem(p, *objective);  // for the constraints' bounds
    REQUIRE(objective->auxiliary_count() > 0);
    for (int trial = 0; trial < 3; ++trial) {
      // A random design (and the start, with amplitudes the floor may cut).
      const Vector model_x = trial == 0 ? p.start : Vector(p.start.cwiseProduct(Vector::NullaryExpr(p.start.size(), [&] { return u(rng); })));
      const Vector aux = objective->auxiliary_start(model_x);
      Vector x(model_x.size() + aux.size());
      x << model_x, aux;
      INFO(name << ", trial " << trial);
      // The objective's own rows and auxiliary bounds (the model's bounds are not its business).
      const auto violation = [&](const Vector& point) {
        const Vector c = objective->constraints(point);
        return std::max({0.0, (c - problem.nonlinear_upper()).maxCoeff(),
                         (objective->auxiliary_lower() - point.tail(aux.size())).maxCoeff()});
      };
      CHECK(violation(x) <= 1e-12 * std::max(1.0, aux.maxCoeff()));
      // Each auxiliary value is tight: lowered by a relative 1e-9 it breaks a row or its bound.
      for (Index j = 0; j < aux.size(); ++j) {
        Vector lower = x;
        lower[model_x.size() + j] -= 1e-9 * aux[j];
        CHECK(violation(lower) > 0);
      }
    }
  }
}

TEST_CASE("certificate: on epigraph objectives the bound stays below the certified optimum at points that are not optimal") {
  for (const std::string objective : {"harmonic", "max"}) {
    OptimizationRequest request = test::paper_request("sevenpoint", objective, "ipopt");
    request.trajectory = coarse_trajectory();
    request.model_options = {{"nonnegative", "true"}};
    const OptimizationResult optimum = optimize(PluginRegistry(), request);
    INFO(objective << ": " << optimum.certificate.describe());
    REQUIRE(optimum.certificate.certified());
    const double z = optimum.optimized_objective;
    // Stopped early (SLSQP after a few evaluations, its point then tightened by the kernel).
    request.solver = "nlopt";
    for (const char* evaluations : {"3", "10", "30"}) {
      request.solver_options = {{"algorithm", "slsqp"}, {"maxeval", evaluations}, {"constraint_tol", "1e-4"}};
      const OptimizationResult early = optimize(PluginRegistry(), request);
      INFO(evaluations << " evaluations: z " << early.optimized_objective << ", " << early.certificate.describe());
      CHECK(early.certificate.lower_bound <= z * (1 + 1e-9));
      CHECK(early.optimized_objective >= z * (1 - 1e-9));
      if (early.optimized_objective > z * (1 + 1e-4)) CHECK_FALSE(early.certificate.certified());
    }
  }
}

TEST_CASE("certificate: non-negative least squares (Lawson-Hanson) meets its optimality conditions") {
  SUBCASE("a closed form: the identity clips the negative entries") {
    const Vector z = nonnegative_least_squares(Matrix::Identity(3, 3), Eigen::Vector3d(1, -2, 3));
    CHECK((z - Eigen::Vector3d(1, 0, 3)).norm() <= 1e-14);
  }
  SUBCASE("random problems: z >= 0, the gradient vanishes on the positive entries and points inwards elsewhere") {
    std::mt19937 rng(7);
    std::normal_distribution<double> normal;
    for (const auto& [rows, cols] : {std::pair<Index, Index>{8, 5}, {5, 12}, {60, 40}}) {
      const Matrix K = Matrix::NullaryExpr(rows, cols, [&] { return normal(rng); });
      const Vector h = Vector::NullaryExpr(rows, [&] { return normal(rng); });
      const Vector z = nonnegative_least_squares(K, h);
      const Vector w = K.transpose() * (h - K * z);  // minus the gradient of |K z - h|^2 / 2
      CAPTURE(rows);
      CAPTURE(cols);
      CHECK(z.minCoeff() >= 0);
      for (Index j = 0; j < cols; ++j) CHECK((z[j] > 0 ? std::abs(w[j]) : w[j]) <= 1e-10 * K.norm() * h.norm());
      CHECK(z.nonZeros() > 0);
    }
  }
}

TEST_CASE("certificate: a negative gap is not certified, and is printed as it is") {
  Certificate c;
  c.available = c.terms_given = true;
  c.objective = 10;
  c.lower_bound = 10.000001;
  c.gap = -1e-7;
  CHECK_FALSE(c.certified());
  CHECK(c.describe().find("gap -1.0e-07 is negative") != std::string::npos);
  c.gap = -1e-9;  // round-off at a point feasible to the solvers' tolerance
  CHECK(c.certified());
  CHECK(c.describe().find("certified to gap -1.0e-09") != std::string::npos);
  c.gap = 1e-7;
  CHECK(c.certified());
}

TEST_CASE("certificate: the kernel refuses certificate terms that break their contract (fixture wrong_certificate)") {
  // rms with its certificate weights x1.5: the minorant is 1.5 f at the point, and its bound lies above f.
  OptimizationRequest request = test::paper_request("sevenpoint", "wrong_certificate", "ipopt");
  request.trajectory = cycloidal_trajectory(std::vector<CycloidalJoint>(6, {0, std::numbers::pi, 10}), 101);
  const PluginRegistry registry({std::string(CFW_FIXTURE_DIR) + "/wrong_certificate"});
  CHECK_THROWS_WITH_AS(optimize(registry, request),
                       doctest::Contains("cfw_objective_wrong_certificate.so): certificate_terms break their contract"),
                       PluginError);
  // The contract check itself: a minorant equal to f but a bound above f at a feasible point.
  Certificate c;
  c.available = c.terms_given = true;
  c.objective = c.minorant = 411.35;
  c.minorant_tolerance = 1e-8;
  c.lower_bound = 617.02;
  c.gap = (c.objective - c.lower_bound) / c.objective;
  CHECK_THROWS_WITH_AS(check_certificate_contract(c, "objective x"),
                       doctest::Contains("objective x: certificate_terms break their contract: they bound the optimum "
                                         "below by 617.02, above the objective 411.35"),
                       PluginError);
  c.primal_infeasibility = 1;  // at an infeasible point a bound above f is no contradiction
  CHECK_NOTHROW(check_certificate_contract(c, "objective x"));

  const test::CommandResult cli = test::run_cli("run --plugin-path '" + std::string(CFW_FIXTURE_DIR) +
                                                "/wrong_certificate' --model sevenpoint --objective wrong_certificate --solver ipopt");
  INFO(cli.output);
  CHECK(cli.exit_code == 3);
  CHECK(cli.output.find("objective wrong_certificate") != std::string::npos);
  CHECK(cli.output.find("certified") == std::string::npos);
}

TEST_CASE("certificate: partly non-negative least squares (the stationarity fit) meets its optimality conditions") {
  SUBCASE("a closed form: the free column fits its row, the non-negative one is clipped") {
    Matrix K(3, 1), F(3, 1);
    K << 1, 0, 1;
    F << 0, 1, 0;
    const PartlyNonnegativeFit fit = partly_nonnegative_least_squares(K, F, Eigen::Vector3d(-1, 2, -3));
    REQUIRE(fit.nonnegative.size() == 1);
    REQUIRE(fit.free.size() == 1);
    CHECK(fit.nonnegative[0] == 0);
    CHECK(std::abs(fit.free[0] - 2) <= 1e-14);
  }
  SUBCASE("random problems: z >= 0; the residual is orthogonal to F, and to K on z's positive entries, and "
          "K^T r <= 0 elsewhere; v is the least-norm choice") {
    std::mt19937 rng(11);
    std::normal_distribution<double> normal;
    // (rows, columns of K, columns of F): either may be empty; 12 > 8 rows makes F rank-deficient.
    for (const auto& [rows, nonnegative, free] :
         {std::tuple<Index, Index, Index>{8, 5, 2}, {30, 10, 6}, {8, 4, 12}, {6, 0, 3}, {10, 7, 0}}) {
      const Matrix K = Matrix::NullaryExpr(rows, nonnegative, [&] { return normal(rng); });
      const Matrix F = Matrix::NullaryExpr(rows, free, [&] { return normal(rng); });
      const Vector h = Vector::NullaryExpr(rows, [&] { return normal(rng); });
      const PartlyNonnegativeFit fit = partly_nonnegative_least_squares(K, F, h);
      CAPTURE(rows);
      CAPTURE(nonnegative);
      CAPTURE(free);
      REQUIRE(fit.nonnegative.size() == nonnegative);
      REQUIRE(fit.free.size() == free);
      const Vector r = h - K * fit.nonnegative - F * fit.free;
      const double scale = 1e-10 * std::max(1.0, K.norm() + F.norm()) * h.norm();
      if (free > 0) {
        CHECK((F.transpose() * r).cwiseAbs().maxCoeff() <= scale);
        const Matrix F_plus = F.completeOrthogonalDecomposition().pseudoInverse();
        CHECK((fit.free - F_plus * (F * fit.free)).norm() <= 1e-10 * std::max(1.0, fit.free.norm()));
      }
      if (nonnegative > 0) {
        CHECK(fit.nonnegative.minCoeff() >= 0);
        const Vector w = K.transpose() * r;
        for (Index j = 0; j < nonnegative; ++j) CHECK((fit.nonnegative[j] > 0 ? std::abs(w[j]) : w[j]) <= scale);
      }
    }
  }
}

TEST_CASE("certificate: a mid-size density model (1260 voxels, below kLargeCertificate) is certified by the exact bound, which stays below the optimum elsewhere") {
  // Between a few hundred and kLargeCertificate variables the dense construction found no bound
  // in minutes (PUMA, paper box, 0.1 m: 54 s, uncertified); a bounded box with disjoint mass rows
  // gets the exact bound over phi at every size.
  const OptionAssignments options{{"region", "paper_box"}, {"resolution", "0.08"}};
  OptimizationRequest request = test::paper_request("density", "rms", "ipopt");
  request.model_options = options;
  const OptimizationResult optimum = optimize(PluginRegistry(), request);
  INFO(optimum.certificate.describe());
  REQUIRE(is_success(optimum.summary.status));
  const Index variables = optimum.summary.x.size();
  CHECK(variables > 1000);
  CHECK(variables <= kLargeCertificate);
  CHECK(optimum.certificate.certified());
  CHECK(optimum.certificate.gap <= kCertifiedGap);
  const double z = optimum.optimized_objective;
  CHECK(optimum.certificate.lower_bound <= z * (1 + 1e-9));

  // At feasible points that are not optimal (the start, and random voxel masses of 1 to 2 times
  // the start's, within the mass rows) the bound is below the optimum and the gap large.
  const Robot robot = default_robot();
  const Regressor regressor(robot, request.trajectory);
  const Parametrisation p = PluginRegistry().create_model("density", options)->parametrise(robot);
  auto objective = PluginRegistry().create_objective("rms", {});
  objective->use_factory(Factory());
  objective = test::composed(objective, regressor, p);
  const Problem problem(p, *objective);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(1, 2);
  for (int trial = 0; trial < 2; ++trial) {
    const Vector x = trial == 0 ? p.start : Vector(p.start.cwiseProduct(Vector::NullaryExpr(p.start.size(), [&] { return u(rng); })));
    REQUIRE(problem.constraint_violation(x) <= 1e-12);
    const Certificate c = certify(problem, *objective, x);
    INFO("trial " << trial << ": " << c.describe());
    CHECK(c.available);
    CHECK(c.lower_bound <= z * (1 + 1e-9));
    CHECK(c.objective > z * (1 + 1e-3));
    CHECK_FALSE(c.certified());
  }
}
