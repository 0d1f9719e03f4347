// The JSON of plugin options and of a solve's outcome, one writer for both documents that hold
// them: cfw run's result.json (`model`, `objective`, `solver`) and cfw bench's results[].
#pragma once

#include <cfw/io.hpp>
#include <cfw/solver.hpp>

#include <nlohmann/json.hpp>

namespace cfw::report {

// {key: value, ...} as given (values are text, as on the command line).
nlohmann::json options_json(const OptionAssignments& options);

// What the solve ended with: status (the kernel's), backend_status, message (escaped with
// printable()), iterations, constraint_violation and the evaluation counts (`evaluations` the
// objective's, then gradient_, hessian_, constraint_ and jacobian_evaluations).
nlohmann::json solve_json(const SolverSummary& summary);

}  // namespace cfw::report
