// NLopt as a cfw solver: SLSQP, MMA, CCSAQ, COBYLA or AUGLAG on cfw::Problem, with constraint
// rows turned into NLopt's  c(x) <= 0  and  h(x) = 0  forms.
#include <cfw/error.hpp>
#include <cfw/plugin.hpp>

#include <nlopt.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <exception>
#include <limits>
#include <new>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace {

const std::string kOwner = "solver nlopt";

// A point counts as feasible (for keeping it as the best one, accepting NLopt's own point and a
// round-off stop) when its violation (Problem::constraint_violation, absolute) is at most the
// constraint_tol option; NLopt's row tolerances are that times max(1, |bound|), so such a point is
// feasible to NLopt too.
// NLopt has no infeasibility test: its ftol/xtol stops also fire at points that violate the
// constraints, so a "converged" point violating them by more than this, or than constraint_tol
// where that is larger, is reported as failed.
constexpr double kInfeasibleViolation = 1e-6;

struct AlgorithmChoice {
  const char* name;
  nlopt::algorithm algorithm;
  bool equalities;  // whether NLopt accepts equality constraints for it as the main algorithm
};

const std::vector<AlgorithmChoice>& algorithms() {
  static const std::vector<AlgorithmChoice> table = {{"slsqp", nlopt::LD_SLSQP, true},
                                                     {"mma", nlopt::LD_MMA, false},
                                                     {"ccsaq", nlopt::LD_CCSAQ, false},
                                                     {"cobyla", nlopt::LN_COBYLA, true},
                                                     {"auglag", nlopt::AUGLAG, true}};
  return table;
}

// AUGLAG folds the constraints into its penalty, so its subsidiary optimizer only sees bounds.
const std::vector<AlgorithmChoice>& local_algorithms() {
  static const std::vector<AlgorithmChoice> table = {{"slsqp", nlopt::LD_SLSQP, true},
                                                     {"lbfgs", nlopt::LD_LBFGS, false},
                                                     {"mma", nlopt::LD_MMA, false},
                                                     {"ccsaq", nlopt::LD_CCSAQ, false},
                                                     {"cobyla", nlopt::LN_COBYLA, true}};
  return table;
}

std::vector<std::string> names(const std::vector<AlgorithmChoice>& table) {
  std::vector<std::string> result;
  for (const auto& choice : table) result.push_back(choice.name);
  return result;
}

const AlgorithmChoice& find(const std::vector<AlgorithmChoice>& table, const std::string& name) {
  for (const auto& choice : table)
    if (name == choice.name) return choice;
  throw cfw::OptionError(kOwner + ": unknown algorithm '" + name + "'");  // the option table prevents this
}

const char* result_name(nlopt::result result) {
  switch (result) {
    case nlopt::SUCCESS: return "NLOPT_SUCCESS";
    case nlopt::STOPVAL_REACHED: return "NLOPT_STOPVAL_REACHED";
    case nlopt::FTOL_REACHED: return "NLOPT_FTOL_REACHED";
    case nlopt::XTOL_REACHED: return "NLOPT_XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED: return "NLOPT_MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED: return "NLOPT_MAXTIME_REACHED";
    default: return "NLOPT_FAILURE";  // failures arrive as exceptions, not results
  }
}

cfw::SolverStatus result_status(nlopt::result result) {
  switch (result) {
    case nlopt::SUCCESS:
    case nlopt::STOPVAL_REACHED:
    case nlopt::FTOL_REACHED:
    case nlopt::XTOL_REACHED: return cfw::SolverStatus::converged;
    case nlopt::MAXEVAL_REACHED: return cfw::SolverStatus::iteration_limit;
    case nlopt::MAXTIME_REACHED: return cfw::SolverStatus::time_limit;
    default: return cfw::SolverStatus::failed;
  }
}

const char* result_message(nlopt::result result) {
  switch (result) {
    case nlopt::SUCCESS: return "NLopt reports success.";
    case nlopt::STOPVAL_REACHED: return "Objective reached the stop value.";
    case nlopt::FTOL_REACHED: return "Objective change fell below ftol_rel or ftol_abs.";
    case nlopt::XTOL_REACHED: return "Step fell below xtol_rel.";
    case nlopt::MAXEVAL_REACHED: return "Maximum number of evaluations reached.";
    case nlopt::MAXTIME_REACHED: return "Time limit reached.";
    default: return "NLopt failed.";
  }
}

// State shared by the callbacks of one solve: evaluation count, best point and history.
struct Run {
  Run(const cfw::Problem& problem, double feasibility_tolerance)
      : problem(problem), feasibility_tolerance(feasibility_tolerance) {}
  const cfw::Problem& problem;
  double feasibility_tolerance;  // the constraint_tol option
  nlopt::opt* optimizer = nullptr;  // to stop NLopt when an evaluation throws or gives NaN
  long evaluations = 0;
  bool has_best = false;
  double best_objective = 0, best_violation = 0;
  cfw::Vector best_x;
  std::vector<cfw::IterationRecord> history;
  std::exception_ptr error;  // first exception of an evaluation, dealt with after NLopt returns
  bool invalid_number = false;  // a NaN value or derivative stopped the run

  // Feasible beats infeasible; among feasible points the lower objective, among infeasible ones
  // the smaller violation. Only improvements enter the history.
  void consider(const cfw::VectorRef& x, double objective) {
    const bool best_feasible = has_best && best_violation <= feasibility_tolerance;
    if (best_feasible && objective >= best_objective) return;  // spares the violation check
    const double violation = problem.constraint_violation(x);
    const bool feasible = violation <= feasibility_tolerance;
    const bool better = !has_best || (feasible && (!best_feasible || objective < best_objective)) ||
                        (!feasible && !best_feasible && violation < best_violation);
    if (!better) return;
    has_best = true;
    best_objective = objective;
    best_violation = violation;
    best_x = x;
    history.push_back({evaluations, objective, violation});
  }

  // NLopt is C underneath: nothing may unwind through it, so stop it and rethrow later.
  void stop_on_exception() {
    if (!error) error = std::current_exception();
    optimizer->force_stop();
  }

  // NLopt's algorithms carry on with NaN (SLSQP until maxeval), so a NaN ends the run here.
  bool stop_on_nan(bool has_nan) {
    if (has_nan) {
      invalid_number = true;
      optimizer->force_stop();
    }
    return has_nan;
  }
};

double objective_callback(unsigned n, const double* x, double* gradient, void* data) {
  auto& run = *static_cast<Run*>(data);
  try {
    const Eigen::Map<const cfw::Vector> point(x, n);
    const double value = run.problem.objective(point);
    Eigen::Map<cfw::Vector> derivative(gradient, gradient != nullptr ? n : 0);
    if (gradient != nullptr) derivative = run.problem.gradient(point);
    ++run.evaluations;
    if (!run.stop_on_nan(std::isnan(value) || derivative.hasNaN())) run.consider(point, value);
    return value;
  } catch (...) {
    run.stop_on_exception();
    return HUGE_VAL;
  }
}

// One row of NLopt's form  sign * (g(x) - bound)  (<= 0 or = 0), g a linear or nonlinear row.
struct Row {
  bool nonlinear;
  cfw::Index index;
  double sign, bound;
};

struct RowBlock {
  Run* run = nullptr;
  std::vector<Row> rows;
  std::vector<double> tolerances;
  bool any_nonlinear = false;

  void add(bool nonlinear, cfw::Index index, double sign, double bound, double tolerance) {
    rows.push_back({nonlinear, index, sign, bound});
    // Relative to the bound, so that large right-hand sides are not held to an absolute tolerance.
    tolerances.push_back(tolerance * std::max(1.0, std::abs(bound)));
    any_nonlinear = any_nonlinear || nonlinear;
  }
};

void constraint_callback(unsigned m, double* result, unsigned n, const double* x, double* gradient,
                         void* data) {
  const auto& block = *static_cast<RowBlock*>(data);
  const cfw::Problem& problem = block.run->problem;
  try {
    const Eigen::Map<const cfw::Vector> point(x, n);
    const cfw::Vector linear = problem.linear_matrix() * point;
    const cfw::Vector nonlinear = block.any_nonlinear ? problem.nonlinear(point) : cfw::Vector();
    cfw::Matrix nonlinear_jacobian;
    if (block.any_nonlinear && gradient != nullptr) nonlinear_jacobian = problem.nonlinear_jacobian(point);
    // NLopt wants the gradient as an m x n row-major array.
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    Eigen::Map<RowMajor> jacobian(gradient, gradient != nullptr ? m : 0, n);
    for (unsigned k = 0; k < m; ++k) {
      const Row& row = block.rows[k];
      result[k] = row.sign * ((row.nonlinear ? nonlinear[row.index] : linear[row.index]) - row.bound);
      if (gradient == nullptr) continue;
      if (row.nonlinear)
        jacobian.row(k) = row.sign * nonlinear_jacobian.row(row.index);
      else
        jacobian.row(k) = row.sign * problem.linear_matrix().row(row.index);
    }
    block.run->stop_on_nan(Eigen::Map<const cfw::Vector>(result, m).hasNaN() || jacobian.hasNaN());
  } catch (...) {
    block.run->stop_on_exception();
  }
}

std::string format_number(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

bool parse_number(const std::string& text, double& value) {
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  return error == std::errc() && stop == end && std::isfinite(value);
}

}  // namespace

class NloptSolver : public cfw::Solver {
 public:
  static cfw::PluginInfo info() {
    using cfw::OptionType;
    return {cfw::PluginKind::solver,
            "nlopt",
            "1.0.0",
            "NLopt local optimizers: SLSQP, MMA, CCSAQ, COBYLA and augmented Lagrangian",
            {{"algorithm", OptionType::choice, "slsqp",
              "slsqp (LD_SLSQP), mma (LD_MMA), ccsaq (LD_CCSAQ), cobyla (LN_COBYLA, derivative-free) "
              "or auglag (AUGLAG around local_algorithm); mma and ccsaq take no equality constraints",
              names(algorithms())},
             {"local_algorithm", OptionType::choice, "slsqp",
              "subsidiary optimizer of algorithm=auglag: slsqp, lbfgs (LD_LBFGS; its line search tends to "
              "end in NLOPT_FAILURE at tight ftol_rel), mma, ccsaq or cobyla",
              names(local_algorithms())},
             {"ftol_rel", OptionType::real, "1e-12", "stop when the objective changes by less than this, "
              "relative to its value (0 = off; not applied to cobyla unless given)", {}, cfw::at_least(0)},
             {"ftol_abs", OptionType::real, "0", "stop when the objective changes by less than this "
              "(0 = off; not applied to cobyla unless given)", {}, cfw::at_least(0)},
             {"xtol_rel", OptionType::real, "1e-10", "stop when every variable changes by less than this, "
              "relative to its value (0 = off)", {}, cfw::at_least(0)},
             {"maxeval", OptionType::integer, "100000", "maximum number of objective evaluations (0 = no limit)", {},
              cfw::at_least(0, std::numeric_limits<int>::max())},
             {"maxtime", OptionType::real, "0", "time limit in seconds (0 = none)", {}, cfw::at_least(0)},
             {"constraint_tol", OptionType::real, "1e-8",
              "feasibility tolerance of each constraint row, scaled by max(1, |bound|); mma and ccsaq "
              "struggle to reach points they count as feasible when it is much smaller", {}, cfw::at_least(0)}},
            "nlopt"};
  }

  explicit NloptSolver(const cfw::Options& options)
      : algorithm_(find(algorithms(), options.text("algorithm"))),
        local_algorithm_(find(local_algorithms(), options.text("local_algorithm"))),
        ftol_rel_(options.real("ftol_rel")),
        ftol_abs_(options.real("ftol_abs")),
        xtol_rel_(options.real("xtol_rel")),
        maxtime_(options.real("maxtime")),
        constraint_tol_(options.real("constraint_tol")),
        ftol_given_(options.is_given("ftol_rel") || options.is_given("ftol_abs")) {
    maxeval_ = static_cast<int>(options.integer("maxeval"));  // within int by its declared range
    // Silently ignoring it would leave the user believing they chose the inner optimizer.
    if (options.is_given("local_algorithm") && algorithm_.algorithm != nlopt::AUGLAG)
      throw cfw::OptionError(kOwner + ": option local_algorithm is only used by algorithm=auglag, not " +
                             algorithm_.name);
    for (const auto& [name, text] : options.native()) {
      double value = 0;
      if (!parse_number(text, value))
        throw cfw::OptionError(kOwner + ": option nlopt." + name + "=" + text +
                               " is invalid: NLopt's algorithm parameters are numbers");
      native_.emplace_back(name, value);
    }
  }

  cfw::SolverCapabilities capabilities() const override {
    cfw::SolverCapabilities can;
    can.equalities = algorithm_.equalities;
    can.uses_gradient = algorithm_.algorithm != nlopt::LN_COBYLA;
    can.reentrant = true;  // an nlopt_opt holds all of a solve's state
    // SLSQP's quasi-Newton matrix and COBYLA's simplex are dense in the variables; MMA and CCSAQ
    // (and L-BFGS under AUGLAG) keep vectors.
    const auto dense = [](nlopt::algorithm a) { return a == nlopt::LD_SLSQP || a == nlopt::LN_COBYLA; };
    can.dense = dense(algorithm_.algorithm) || (algorithm_.algorithm == nlopt::AUGLAG && dense(local_algorithm_.algorithm));
    can.hint = std::string("algorithm=") + algorithm_.name + " takes no equality constraints: use slsqp, cobyla or auglag";
    return can;
  }

  cfw::SolverResult solve(const cfw::Problem& problem) override {
    const cfw::Index n = problem.variable_count();
    Run run(problem, constraint_tol_);
    RowBlock inequalities, equalities;
    inequalities.run = equalities.run = &run;
    split_rows(problem, inequalities, equalities);

    cfw::SolverResult summary;
    summary.solver = std::string("nlopt ") + algorithm_.name +
                     (algorithm_.algorithm == nlopt::AUGLAG ? std::string("+") + local_algorithm_.name : "");
    summary.x = problem.start();
    try {
      nlopt::opt optimizer(algorithm_.algorithm, static_cast<unsigned>(n));  // callbacks point at it: never moved
      run.optimizer = &optimizer;
      configure(optimizer, problem, run, inequalities, equalities);

      std::vector<double> x(problem.start().data(), problem.start().data() + n);  // within bounds: Problem projects it
      double objective = 0;
      try {
        const nlopt::result result = optimizer.optimize(x, objective);
        summary.status = result_status(result);
        summary.backend_status = result_name(result);
        summary.message = result_message(result);
        summary.x = Eigen::Map<const cfw::Vector>(x.data(), n);
        const double violation = problem.constraint_violation(summary.x);
        const bool best_feasible = run.has_best && run.best_violation <= constraint_tol_;
        if (best_feasible && violation > constraint_tol_) {
          // NLopt 2.7 may return its last point rather than its best (stevengj/nlopt#57); CCSA's
          // last points often lie just outside active constraints.
          keep_best(summary, run);
          summary.message += " NLopt's own point (objective " + format_number(objective) + ", violation " +
                             format_number(violation) + ") is replaced by the best feasible point evaluated.";
        } else if (summary.status == cfw::SolverStatus::converged &&
                   violation > std::max(kInfeasibleViolation, constraint_tol_)) {
          summary.status = cfw::SolverStatus::failed;
          summary.message += " But the point violates the constraints by " + format_number(violation) +
                             ": the algorithm stalled or the problem is infeasible.";
        }
      } catch (const nlopt::roundoff_limited&) {
        summary.backend_status = "NLOPT_ROUNDOFF_LIMITED";
        keep_best(summary, run);
        const bool feasible = run.has_best && run.best_violation <= constraint_tol_;
        const bool moved = run.has_best && run.best_x != problem.start();
        if (feasible && moved) {
          summary.status = cfw::SolverStatus::acceptable;
          summary.message = "Stopped by round-off at a feasible point; NLopt notes the result is usually "
                            "still useful.";
        } else {
          summary.status = cfw::SolverStatus::numerical_failure;
          summary.message = feasible ? "Stopped by round-off without leaving the starting point."
                                     : "Stopped by round-off before reaching a feasible point.";
        }
      }
    } catch (const nlopt::forced_stop&) {
      if (run.error) {
        try {
          std::rethrow_exception(run.error);
        } catch (const cfw::Error&) {
          throw;  // a set-up fault (e.g. an objective returning the wrong size), not a numerical outcome
        } catch (const std::exception& error) {
          fail(summary, run, "NLOPT_FORCED_STOP", std::string("An evaluation failed: ") + error.what());
        } catch (...) {
          fail(summary, run, "NLOPT_FORCED_STOP", "An evaluation threw an unknown exception.");
        }
      } else if (run.invalid_number) {
        fail(summary, run, "NLOPT_FORCED_STOP", "Stopped at a NaN in the objective, the constraints or their derivatives.");
        summary.status = cfw::SolverStatus::numerical_failure;
      } else {
        fail(summary, run, "NLOPT_FORCED_STOP", "NLopt was forced to stop.");
      }
    } catch (const cfw::Error&) {
      throw;
    } catch (const std::invalid_argument& error) {
      fail(summary, run, "NLOPT_INVALID_ARGS", std::string("NLopt rejected its arguments: ") + error.what());
    } catch (const std::bad_alloc&) {
      fail(summary, run, "NLOPT_OUT_OF_MEMORY", "NLopt ran out of memory.");
    } catch (const std::exception& error) {
      fail(summary, run, "NLOPT_FAILURE", std::string("NLopt failed: ") + error.what());
    }
    summary.iterations = run.evaluations;
    summary.history = std::move(run.history);
    return summary;
  }

 private:
  // Each finite side of a row becomes an inequality; a row with equal sides one equality.
  void split_rows(const cfw::Problem& problem, RowBlock& inequalities, RowBlock& equalities) const {
    const auto add = [&](bool nonlinear, cfw::Index index, double lower, double upper) {
      if (lower == upper && std::isfinite(lower)) {
        equalities.add(nonlinear, index, 1.0, lower, constraint_tol_);
        return;
      }
      if (std::isfinite(upper)) inequalities.add(nonlinear, index, 1.0, upper, constraint_tol_);
      if (std::isfinite(lower)) inequalities.add(nonlinear, index, -1.0, lower, constraint_tol_);
    };
    for (cfw::Index r = 0; r < problem.linear_count(); ++r)
      add(false, r, problem.linear_lower()[r], problem.linear_upper()[r]);
    for (cfw::Index r = 0; r < problem.nonlinear_count(); ++r)
      add(true, r, problem.nonlinear_lower()[r], problem.nonlinear_upper()[r]);
  }

  // `maxtime`: the option, or cfw's time limit (Problem::seconds_left) when that is sooner.
  void stopping(nlopt::opt& optimizer, double maxtime) const {
    // COBYLA often evaluates the same objective value twice in a row, which passes any ftol test
    // far from the optimum; its own trust radius (xtol_rel) is the reliable stop.
    const bool use_ftol = ftol_given_ || optimizer.get_algorithm() != nlopt::LN_COBYLA;
    optimizer.set_ftol_rel(use_ftol ? ftol_rel_ : 0.0);
    optimizer.set_ftol_abs(use_ftol ? ftol_abs_ : 0.0);
    optimizer.set_xtol_rel(xtol_rel_);
    optimizer.set_maxeval(maxeval_);
    optimizer.set_maxtime(maxtime);
  }

  void configure(nlopt::opt& optimizer, const cfw::Problem& problem, Run& run, RowBlock& inequalities,
                 RowBlock& equalities) const {
    const cfw::Index n = problem.variable_count();
    optimizer.set_lower_bounds(std::vector<double>(problem.lower().data(), problem.lower().data() + n));
    optimizer.set_upper_bounds(std::vector<double>(problem.upper().data(), problem.upper().data() + n));
    optimizer.set_min_objective(objective_callback, &run);
    if (!inequalities.rows.empty())
      optimizer.add_inequality_mconstraint(constraint_callback, &inequalities, inequalities.tolerances);
    if (!equalities.rows.empty())
      optimizer.add_equality_mconstraint(constraint_callback, &equalities, equalities.tolerances);
    const double left = problem.seconds_left();
    // NLopt's 0 means no limit: a limit already passed becomes the smallest positive one.
    const double maxtime = std::isinf(left) ? maxtime_
                           : maxtime_ > 0   ? std::min(maxtime_, std::max(left, 1e-9))
                                            : std::max(left, 1e-9);
    stopping(optimizer, maxtime);
    if (algorithm_.algorithm == nlopt::AUGLAG) {
      nlopt::opt local(local_algorithm_.algorithm, static_cast<unsigned>(n));
      stopping(local, maxtime);
      optimizer.set_local_optimizer(local);
    }
    for (const auto& [name, value] : native_) optimizer.set_param(name.c_str(), value);
  }

  static void keep_best(cfw::SolverResult& summary, const Run& run) {
    if (!run.has_best) return;
    summary.x = run.best_x;
  }

  static void fail(cfw::SolverResult& summary, const Run& run, const char* backend_status,
                   const std::string& message) {
    summary.status = cfw::SolverStatus::failed;
    summary.backend_status = backend_status;
    summary.message = message;
    keep_best(summary, run);
  }

  const AlgorithmChoice& algorithm_;
  const AlgorithmChoice& local_algorithm_;
  double ftol_rel_, ftol_abs_, xtol_rel_, maxtime_, constraint_tol_;
  bool ftol_given_;
  int maxeval_ = 0;
  std::vector<std::pair<std::string, double>> native_;
};

CFW_EXPORT_SOLVER(NloptSolver)
