// Constraint screening (Objective::update_working_set, the kernel's rounds in optimize()) with
// the max objective: the working set's rows are the full problem's rows at its samples, checked
// against an unscreened instance; a sample that exceeds its peak joins it, found independently
// from direct Newton-Euler; and a screened solve reaches the full epigraph's optimum with Ipopt
// and SLSQP, where the optimum's peak was not in the first working set.
#include "support.hpp"

#include <cfw/optimization.hpp>
#include <cfw/reactions.hpp>
#include <cfw/registry.hpp>

#include <doctest/doctest.h>

#include <numbers>
#include <random>
#include <set>

using namespace cfw;

namespace {

constexpr Index kJoints = 6, kTerms = 12;  // the PUMA, force and moment per joint (max's term order)

Trajectory puma_trajectory(Index samples) {
  return cycloidal_trajectory(std::vector<CycloidalJoint>(kJoints, {0, std::numbers::pi, 10}), samples);
}

std::shared_ptr<Objective> prepared_max(const Regressor& regressor, const Parametrisation& p,
                                        const OptionAssignments& options) {
  auto objective = PluginRegistry().create_objective("max", options);
  return test::composed(objective, regressor, p);
}

Vector with_peaks(const Objective& objective, const Vector& x) {
  const Vector aux = objective.auxiliary_start(x);
  Vector y(x.size() + aux.size());
  y << x, aux;
  return y;
}

// Term j's magnitudes (columns of force, moment by joint, as max orders its terms).
Vector term_magnitudes(const ReactionHistory& history, Index j) {
  return j % 2 == 0 ? Vector(history.force.col(j / 2)) : Vector(history.moment.col(j / 2));
}

// The local maxima in time of v (a plateau by its first sample) that exceed `limit`, each with
// its two neighbours.
std::set<Index> local_maxima_above(const Vector& v, double limit) {
  std::set<Index> out;
  const Index n = v.size();
  for (Index t = 0; t < n; ++t)
    if ((t == 0 || v[t] > v[t - 1]) && (t + 1 == n || v[t] >= v[t + 1]) && v[t] > limit)
      for (Index u = std::max<Index>(t - 1, 0); u <= std::min(t + 1, n - 1); ++u) out.insert(u);
  return out;
}

// The rows of the unscreened (full) constraint vector or matrix that belong to `sets`.
std::vector<Index> full_rows(const std::vector<std::set<Index>>& sets, Index samples) {
  std::vector<Index> rows;
  for (Index j = 0; j < static_cast<Index>(sets.size()); ++j)
    for (const Index t : sets[j]) rows.push_back(j * samples + t);
  return rows;
}

// Checks the screened objective's constraint functions against the unscreened one's rows.
void check_rows(const Objective& screened, const Objective& full, const std::vector<Index>& rows, const Vector& y) {
  const Index m = static_cast<Index>(rows.size());
  REQUIRE(screened.constraint_bounds().count() == m);
  const Vector c = screened.constraints(y), c_full = full.constraints(y);
  const Matrix jac = screened.constraint_jacobian(y), jac_full = full.constraint_jacobian(y);
  Vector multipliers(m), multipliers_full = Vector::Zero(c_full.size());
  for (Index r = 0; r < m; ++r) {
    CHECK(c[r] == doctest::Approx(c_full[rows[r]]).epsilon(1e-12));
    CHECK((jac.row(r) - jac_full.row(rows[r])).norm() <= 1e-12 * jac_full.row(rows[r]).norm());
    multipliers[r] = multipliers_full[rows[r]] = 0.1 + 0.01 * static_cast<double>(r % 7);
  }
  CHECK((Matrix(screened.sparse_constraint_jacobian(y)) - jac).cwiseAbs().maxCoeff() == 0);
  const Matrix h = screened.constraint_hessian(y, multipliers), h_full = full.constraint_hessian(y, multipliers_full);
  CHECK((h - h_full).norm() <= 1e-12 * h_full.norm());
}

OptimizationResult solve_max(const std::string& solver, const OptionAssignments& solver_options, bool screen,
                             Index samples) {
  OptimizationRequest request = test::paper_request("sevenpoint", "max", solver);
  request.trajectory = puma_trajectory(samples);
  request.objective_options = {{"screen", screen ? "true" : "false"}};
  request.solver_options = solver_options;
  return optimize(PluginRegistry(), request);
}

}  // namespace

TEST_CASE("screening: max's first working set is every term's local maxima at the start, its rows the full problem's") {
  const Index N = 101;
  const Robot robot = default_robot();
  const Trajectory trajectory = puma_trajectory(N);
  const Regressor regressor(robot, trajectory);
  const Parametrisation p = PluginRegistry().create_model("sevenpoint", {})->parametrise(robot);
  const auto full = prepared_max(regressor, p, {{"screen", "false"}});
  const auto screened = prepared_max(regressor, p, {});
  const Vector y = with_peaks(*full, p.start);

  CHECK_FALSE(full->update_working_set(y));  // screen=false: every sample, always
  CHECK(full->constraint_bounds().count() == kTerms * N);
  REQUIRE(screened->update_working_set(y));

  // Independently: local maxima of direct Newton-Euler magnitudes on the start design.
  const ReactionHistory history = reaction_history(robot.with_inertial_parameters(p.map * p.start + p.offset), trajectory);
  std::vector<std::set<Index>> sets;
  for (Index j = 0; j < kTerms; ++j) sets.push_back(local_maxima_above(term_magnitudes(history, j), -1));
  const std::vector<Index> rows = full_rows(sets, N);
  CHECK(static_cast<Index>(rows.size()) < kTerms * N / 4);
  check_rows(*screened, *full, rows, y);
  check_rows(*screened, *full, rows, with_peaks(*full, p.start + Vector::Constant(p.start.size(), 0.3)));
}

TEST_CASE("screening: the local maxima that exceed their peak variable join the working set, with their neighbours") {
  const Index N = 101;
  const Robot robot = default_robot();
  const Trajectory trajectory = puma_trajectory(N);
  const Regressor regressor(robot, trajectory);
  const Parametrisation p = PluginRegistry().create_model("sevenpoint", {})->parametrise(robot);
  const auto full = prepared_max(regressor, p, {{"screen", "false"}});
  const auto screened = prepared_max(regressor, p, {});
  REQUIRE(screened->update_working_set(with_peaks(*full, p.start)));

  // Another design, with every peak variable at 0.8 of its term's peak there.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const Vector x = p.start + Vector::NullaryExpr(p.start.size(), [&] { return u(rng); });
  Vector y = with_peaks(*full, x);
  y.tail(kTerms) *= 0.8;
  const ReactionHistory start = reaction_history(robot.with_inertial_parameters(p.map * p.start + p.offset), trajectory);
  const ReactionHistory moved = reaction_history(robot.with_inertial_parameters(p.map * x + p.offset), trajectory);
  std::vector<std::set<Index>> sets;
  bool grows = false;
  for (Index j = 0; j < kTerms; ++j) {
    std::set<Index> set = local_maxima_above(term_magnitudes(start, j), -1);
    const std::set<Index> violated = local_maxima_above(term_magnitudes(moved, j), y[x.size() + j]);
    for (const Index t : violated) grows |= set.insert(t).second;
    sets.push_back(set);
  }
  REQUIRE(grows);  // the case does what it is for: some violated maximum was not in the set
  CHECK(screened->update_working_set(y));
  check_rows(*screened, *full, full_rows(sets, N), y);
  // At the full problem's peaks no sample exceeds: nothing to add.
  CHECK_FALSE(screened->update_working_set(with_peaks(*full, x)));
  CHECK(screened->constraint_bounds().count() == static_cast<Index>(full_rows(sets, N).size()));
}

TEST_CASE("screening: the screened solve reaches the full epigraph's optimum with ipopt and slsqp, adding a peak") {
  // 201 samples: at 101 SLSQP on every sample's row stops at its start (FTOL), screened it does not.
  const Index N = 201;
  const OptionAssignments ipopt_options{{"mu_strategy", "monotone"}, {"ipopt.mu_init", "1e-4"}};
  const Vector half = Vector::Constant(kJoints, 0.5);
  for (const auto& [solver, options] : {std::pair{std::string("ipopt"), ipopt_options},
                                        std::pair{std::string("nlopt"), OptionAssignments{{"algorithm", "slsqp"}}}}) {
    INFO(solver);
    const OptimizationResult screened = solve_max(solver, options, true, N);
    const OptimizationResult full = solve_max(solver, options, false, N);
    INFO(screened.summary.full());
    INFO(full.summary.full());
    REQUIRE(is_success(screened.solver_status));
    REQUIRE(is_success(full.solver_status));
    CHECK(full.summary.working_set_rows.empty());
    REQUIRE(screened.summary.working_set_rows.size() >= 2);  // at least one round added samples
    CHECK(screened.summary.working_set_rows.back() < kTerms * N / 2);
    CHECK(screened.optimized_objective == doctest::Approx(full.optimized_objective).epsilon(1e-7));
    // The reported z is the true weighted peak sum of the design over every sample (so the point
    // is feasible for every sample's row).
    const auto peaks = [&](const ReactionHistory& h) {
      return half.dot(h.force.colwise().maxCoeff().transpose()) + half.dot(h.moment.colwise().maxCoeff().transpose());
    };
    CHECK(screened.optimized_objective == doctest::Approx(peaks(screened.optimized_history)).epsilon(1e-9));
    CHECK(screened.summary.constraint_violation < 1e-6);

    // Some term's peak at the optimum is at a sample the first working set did not hold.
    bool added_peak = false;
    for (Index j = 0; j < kTerms; ++j) {
      const std::set<Index> first = local_maxima_above(term_magnitudes(screened.original_history, j), -1);
      Index peak = 0;
      term_magnitudes(screened.optimized_history, j).maxCoeff(&peak);
      added_peak |= first.count(peak) == 0;
    }
    CHECK(added_peak);
  }
}

TEST_CASE("screening: a working set still growing after 30 rounds ends the solve as iteration_limit") {
  OptimizationRequest request = test::paper_request("sevenpoint", "never_settles", "nlopt");
  request.solver_options = {{"algorithm", "slsqp"}};
  const OptimizationResult r = optimize(PluginRegistry({std::string(CFW_FIXTURE_DIR) + "/never_settles"}), request);
  INFO(r.summary.full());
  CHECK(r.summary.status == SolverStatus::iteration_limit);
  CHECK(r.summary.message.find("Screening: the working set still grew after 30 rounds.") != std::string::npos);
  REQUIRE(r.summary.working_set_rows.size() == 30);
  for (Index k = 0; k < 30; ++k) CHECK(r.summary.working_set_rows[k] == k + 1);
  CHECK(r.optimized_objective == doctest::Approx(1).epsilon(1e-9));
}
