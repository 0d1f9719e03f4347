#include "summary_json.hpp"

#include <cfw/error.hpp>

namespace cfw::report {

using nlohmann::json;

json options_json(const OptionAssignments& options) {
  json object = json::object();
  for (const auto& [key, value] : options) object[key] = value;
  return object;
}

json solve_json(const SolverSummary& summary) {
  const EvaluationCounts& counts = summary.evaluations;
  return {{"status", to_string(summary.status)},
          {"backend_status", printable(summary.backend_status)},
          {"message", printable(summary.message)},
          {"iterations", summary.iterations},
          {"constraint_violation", summary.constraint_violation},
          {"evaluations", counts.objective},
          {"gradient_evaluations", counts.gradient},
          {"hessian_evaluations", counts.hessian},
          {"constraint_evaluations", counts.constraints},
          {"jacobian_evaluations", counts.jacobian}};
}

}  // namespace cfw::report
