#include <cfw/error.hpp>
#include <cfw/solver.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace cfw {

std::string to_string(SolverStatus status) {
  switch (status) {
    case SolverStatus::converged: return "converged";
    case SolverStatus::acceptable: return "acceptable";
    case SolverStatus::iteration_limit: return "iteration_limit";
    case SolverStatus::time_limit: return "time_limit";
    case SolverStatus::infeasible: return "infeasible";
    case SolverStatus::numerical_failure: return "numerical_failure";
    case SolverStatus::failed: return "failed";
    case SolverStatus::uncertified: return "uncertified";
    case SolverStatus::stalled: return "stalled";
  }
  return "unknown";
}

bool is_success(SolverStatus status) {
  return status == SolverStatus::converged || status == SolverStatus::acceptable;
}

std::string SolverSummary::brief() const {
  return fmt::format("{}: {} ({}), objective {:.9g} -> {:.9g}, {} iterations, {} f / {} grad evaluations, "
                     "{:.3f} s, max violation {:.2e}",
                     printable(solver), to_string(status), printable(backend_status), initial_objective, objective, iterations,
                     evaluations.objective, evaluations.gradient, seconds, constraint_violation);
}

std::string SolverSummary::full() const {
  std::string out;
  // The solver's own texts (name, back-end status, message) are printed escaped.
  const auto row = [&out](const char* key, const std::string& value) {
    out += fmt::format("  {:<22}{}\n", key, printable(value));
  };
  row("solver", solver);
  row("status", fmt::format("{} (back-end: {})", to_string(status), backend_status));
  if (!message.empty()) row("message", message);
  row("initial objective", fmt::format("{:.9g}", initial_objective));
  row("final objective", fmt::format("{:.9g}", objective));
  row("iterations", std::to_string(iterations));
  row("evaluations", fmt::format("f {}, gradient {}, Hessian {}, constraints {}, Jacobian {}", evaluations.objective,
                                 evaluations.gradient, evaluations.hessian, evaluations.constraints,
                                 evaluations.jacobian));
  row("wall time", fmt::format("{:.4f} s", seconds));
  row("constraint violation", fmt::format("{:.3e}", constraint_violation));
  if (!working_set_rows.empty())
    row("screening", fmt::format("{} rounds, working set of {} constraint rows", working_set_rows.size(),
                                 fmt::join(working_set_rows, " -> ")));
  return out;
}

}  // namespace cfw
