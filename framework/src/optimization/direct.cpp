// Evaluation: how a request's objective is evaluated, and the plugin that evaluates it.
#include <cfw/error.hpp>
#include <cfw/optimization.hpp>

#include <fmt/format.h>

namespace cfw {

std::string to_string(Evaluation evaluation) {
  return evaluation == Evaluation::direct ? "direct" : "regressor";
}

Evaluation parse_evaluation(const std::string& text, const std::string& where) {
  if (text == "regressor") return Evaluation::regressor;
  if (text == "direct") return Evaluation::direct;
  const std::string suggestion = closest_match(text, {"regressor", "direct"});
  throw OptionError(fmt::format("{}: unknown evaluation '{}'{}; expected regressor or direct", where, text,
                                suggestion.empty() ? "" : fmt::format(" (did you mean '{}'?)", suggestion)));
}

std::string evaluated_objective(const PluginRegistry& registry, const OptimizationRequest& request) {
  if (request.evaluation == Evaluation::regressor) return request.objective;
  const std::string direct = request.objective + "_direct";
  if (!registry.has(PluginKind::objective, direct))
    throw OptionError(fmt::format("evaluation direct: objective '{}' has no direct evaluation (no objective plugin "
                                  "'{}'): use evaluation regressor for {}",
                                  printable(request.objective), printable(direct), printable(request.objective)));
  return direct;
}

void check_direct_evaluation(const PluginRegistry& registry, const OptimizationRequest& request) {
  registry.create_objective(evaluated_objective(registry, request), request.objective_options);
}

}  // namespace cfw
