// Solver: minimises an assembled Problem and returns what happened (SolverResult); the kernel
// reports it with what it measured (SolverSummary).
#pragma once

#include <cfw/problem.hpp>
#include <cfw/types.hpp>

#include <string>
#include <utility>
#include <vector>

namespace cfw {

// Unified termination status; the back-end's own status is kept beside it.
enum class SolverStatus {
  converged,             // the back-end's convergence test passed
  acceptable,            // converged to a looser, back-end-defined "acceptable" level
  iteration_limit,       // iteration or evaluation budget exhausted
  time_limit,
  infeasible,
  numerical_failure,     // round-off, NaN, restoration failure ...
  failed,                // any other back-end failure
  // Set by the kernel, never by a solver, when it does not accept a solver's claimed success
  // (cfw/optimization.hpp, judged_status):
  uncertified,           // the objective offers a certificate and it does not certify the point
  stalled                // the point is no better than the start
};
std::string to_string(SolverStatus status);
bool is_success(SolverStatus status);  // converged or acceptable (exit 0)

struct IterationRecord {
  long iteration = 0;
  double objective = 0;
  double constraint_violation = 0;
};

// What a solver returns: its own account of the solve, nothing the kernel measures.
struct SolverResult {
  std::string solver;             // plugin name and algorithm ("nlopt slsqp"); empty: the plugin's name
  SolverStatus status = SolverStatus::failed;
  std::string backend_status;     // e.g. "Solve_Succeeded", "NLOPT_FTOL_REACHED"
  std::string message;
  Vector x;                       // best point found (model variables then auxiliary ones)
  long iterations = 0;
  std::vector<IterationRecord> history;
};

// What the kernel reports of a solve (OptimizationResult::summary): the solver's result, with
// status and message as the kernel judged them and x at the tight auxiliaries in the model's
// variables, and what the kernel measured around it. The certificate is OptimizationResult's.
struct SolverSummary : SolverResult {
  double initial_objective = 0;   // at the start point
  double objective = 0;           // at x
  EvaluationCounts evaluations;
  double seconds = 0;             // wall time of the solve
  double constraint_violation = 0;
  // A screened solve (Objective::update_working_set): the constraint rows the solver saw in each
  // round, the last being the final working set; empty without screening. iterations,
  // evaluations and seconds are then the rounds' totals.
  std::vector<Index> working_set_rows;

  std::string brief() const;  // one line
  std::string full() const;   // a small table
};

// What a solver, configured by its options, can take. The kernel checks a problem against it
// before solving and refuses a mismatch with a message naming the solver, what the problem has
// and `hint` (e.g. which algorithm would take it).
struct SolverCapabilities {
  bool bounds = true;                 // finite variable bounds
  bool linear_inequalities = true;    // rows lower <= A x <= upper with lower < upper
  bool nonlinear_inequalities = true; // objective constraints c(x) with lower < upper
  bool equalities = true;             // linear or nonlinear rows with lower == upper
  bool uses_gradient = true;          // informational: false for derivative-free methods
  std::string hint;
  // Whether solves may overlap in one process (cfw bench --jobs). `shared_state` names back-end
  // library state that solves share whatever plugin runs them (e.g. "mumps": MUMPS keeps global
  // state), and no two solves with the same tag run at once. Without a tag, a solver that is not
  // reentrant runs one solve at a time; a reentrant one any number.
  bool reentrant = false;
  std::string shared_state;
  // Solvers that keep dense O(n^2) matrices over the variables (SLSQP's quasi-Newton matrix,
  // COBYLA's simplex) say so; the kernel refuses a problem of more than kDenseVariableLimit
  // variables for them (exit 2), naming the solver and the limit.
  bool dense = false;
  // The option that turns the back-end's own log on (`cfw run --verbose`), e.g. Ipopt's
  // {"print_level", "5"}; an empty name when the solver has none (cfw then traces evaluations).
  std::pair<std::string, std::string> log_option;
};

// The most variables (model and auxiliary) a `dense` solver is given: 2000^2 doubles are 32 MB,
// and their O(n^3) work per iteration already takes seconds there (README "Memory").
inline constexpr Index kDenseVariableLimit = 2000;

class Solver {
 public:
  virtual ~Solver();
  virtual SolverCapabilities capabilities() const { return {}; }
  // Never throws for numerical trouble: the outcome goes in the result. The kernel measures the
  // rest (objective values, counts, times, violation: SolverSummary).
  virtual SolverResult solve(const Problem& problem) = 0;
};

}  // namespace cfw
