// Solver "gradient_descent" (SDK example): projected gradient descent for problems with variable
// bounds and nothing else,
//     x_{k+1} = P(x_k - a_k grad f(x_k)),     P(x) = min(max(x, lower), upper),
// the step a_k found by backtracking (halving) from twice the previous one until the Armijo
// condition f(x_{k+1}) <= f(x_k) + 1e-4 grad f(x_k)^T (x_{k+1} - x_k) holds. It stops when the
// projected gradient |P(x - grad f) - x|_inf is at most tol * max(1, |f|) (a first-order
// stationary point of the bound-constrained problem, relative to the objective's size since its
// gradient carries the round-off of f), after max_iter iterations, or when no step decreases f.
//
// capabilities() declares bounds only, so the kernel refuses problems with linear or nonlinear
// constraints or equalities before solve() is called, naming what the problem has and the hint.
//
// | option       | type | default | meaning                                  |
// |--------------|------|---------|------------------------------------------|
// | max_iter     | int  | 10000   | iteration limit                          |
// | tol          | real | 1e-8    | stop at projected gradient <= tol * max(1, abs f) |
// | initial_step | real | 1       | the first trial step a_0 (> 0)           |
#include <cfw/error.hpp>
#include <cfw/plugin.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace {

using cfw::Vector;

std::string number(double value) {
  std::ostringstream out;
  out.precision(3);
  out << value;
  return out.str();
}

class GradientDescent final : public cfw::Solver {
 public:
  explicit GradientDescent(const cfw::Options& options)
      : max_iter_(options.integer("max_iter")), tol_(options.real("tol")), initial_step_(options.real("initial_step")) {
    if (max_iter_ < 0 || !(tol_ >= 0) || !(initial_step_ > 0))
      throw cfw::OptionError("solver gradient_descent: need max_iter >= 0, tol >= 0 and initial_step > 0");
  }

  static cfw::PluginInfo info() {
    using cfw::OptionType;
    return {cfw::PluginKind::solver,
            "gradient_descent",
            "1.0.0",
            "projected gradient descent with Armijo backtracking, for bound-constrained problems",
            {{"max_iter", OptionType::integer, "10000", "maximum number of iterations", {}},
             {"tol", OptionType::real, "1e-8",
              "stop when the projected gradient |P(x - grad f) - x|_inf <= tol * max(1, |f|)", {}},
             {"initial_step", OptionType::real, "1", "the first trial step length (> 0)", {}}},
            ""};
  }

  cfw::SolverCapabilities capabilities() const override {
    cfw::SolverCapabilities can;
    can.linear_inequalities = can.nonlinear_inequalities = can.equalities = false;
    can.hint = "gradient_descent takes variable bounds only; use --solver ipopt or nlopt for constrained problems";
    return can;
  }

  cfw::SolverResult solve(const cfw::Problem& problem) override {
    const auto project = [&](const Vector& x) { return Vector(x.cwiseMax(problem.lower()).cwiseMin(problem.upper())); };
    cfw::SolverResult summary;
    Vector x = project(problem.start());
    double f = problem.objective(x);
    summary.status = cfw::SolverStatus::iteration_limit;
    summary.backend_status = "MAX_ITER";
    double step = initial_step_;
    for (long k = 0; k <= max_iter_; ++k) {
      const Vector g = problem.gradient(x);
      if (!std::isfinite(f) || !g.allFinite()) {
        summary.status = cfw::SolverStatus::numerical_failure;
        summary.backend_status = "NOT_FINITE";
        summary.message = "the objective or its gradient is not finite";
        break;
      }
      const double stationarity = (project(x - g) - x).cwiseAbs().maxCoeff();
      summary.history.push_back({k, f, 0.0});
      if (stationarity <= tol_ * std::max(1.0, std::abs(f))) {
        summary.status = cfw::SolverStatus::converged;
        summary.backend_status = "PROJECTED_GRADIENT_TOL";
        summary.message = "projected gradient " + number(stationarity) + " <= tol * max(1, |f|)";
        break;
      }
      if (k == max_iter_) {
        summary.message = "projected gradient " + number(stationarity) + " after " + std::to_string(k) + " iterations";
        break;
      }
      // Backtracking from twice the last accepted step.
      step *= 2;
      Vector trial;
      double f_trial = 0;
      bool accepted = false;
      for (int halvings = 0; halvings < 60 && !accepted; ++halvings, step /= 2) {
        trial = project(x - step * g);
        f_trial = problem.objective(trial);
        accepted = std::isfinite(f_trial) && f_trial <= f + 1e-4 * g.dot(trial - x);
      }
      if (!accepted) {
        summary.status = cfw::SolverStatus::numerical_failure;
        summary.backend_status = "LINE_SEARCH_FAILED";
        summary.message = "no step decreases the objective (projected gradient " + number(stationarity) + ")";
        break;
      }
      step *= 2;  // undo the last halving of the loop
      x = trial;
      f = f_trial;
      summary.iterations = k + 1;
    }
    summary.x = x;
    return summary;
  }

 private:
  long max_iter_;
  double tol_, initial_step_;
};

}  // namespace

CFW_EXPORT_SOLVER(GradientDescent)
