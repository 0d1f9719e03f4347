#include "bench/plan.hpp"

#include <cfw/error.hpp>
#include <cfw/plugin.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>

namespace cfw::bench {

void merge(OptionList& into, const Setting& setting) {
  into.erase(std::remove_if(into.begin(), into.end(), [&](const Setting& s) { return s.key == setting.key; }),
             into.end());
  into.push_back(setting);
}

OptionAssignments assignments(const OptionList& settings) {
  OptionAssignments out;
  for (const auto& s : settings) out.emplace_back(s.key, s.value);
  return out;
}

bool plain_name(const std::string& name, bool colon) {
  if (name.empty()) return false;
  for (const char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.' && c != '+' &&
        !(colon && c == ':'))
      return false;
  return true;
}

std::vector<std::string> split_solver_list(const std::string& text) {
  std::vector<std::string> specs;
  std::size_t start = 0;
  for (;;) {
    const auto comma = text.find(',', start);
    std::string spec = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    spec.erase(0, spec.find_first_not_of(" \t"));
    spec.erase(spec.find_last_not_of(" \t") + 1);
    if (spec.empty())
      throw InputError(fmt::format("--solvers: '{}' has an empty entry; expected e.g. ipopt,nlopt:slsqp", text));
    specs.push_back(spec);
    if (comma == std::string::npos) return specs;
    start = comma + 1;
  }
}

SolverSpec parse_spec(const PluginRegistry& registry, const std::string& spec, const std::string& where) {
  SolverSpec out{spec, spec, ""};
  const auto colon = spec.find(':');
  if (colon != std::string::npos) {
    out.plugin = spec.substr(0, colon);
    out.algorithm = spec.substr(colon + 1);
  }
  if (!plain_name(out.plugin, false) || (colon != std::string::npos && !plain_name(out.algorithm, false)))
    throw InputError(fmt::format("{}: '{}' is not a solver: expected NAME or NAME:ALGORITHM (e.g. ipopt, nlopt:slsqp)",
                                 where, spec));
  PluginEntry entry;
  try {
    entry = registry.find(PluginKind::solver, out.plugin);
  } catch (const PluginError& e) {
    throw PluginError(fmt::format("{}: {}", where, e.what()));
  }
  if (!out.algorithm.empty()) {
    const auto option = std::find_if(entry.info.options.begin(), entry.info.options.end(),
                                     [](const OptionSpec& o) { return o.name == "algorithm"; });
    if (option == entry.info.options.end())
      throw InputError(fmt::format("{}: solver {} has no algorithm option: write '{}' (options as solver_options)", where,
                                   out.plugin, out.plugin));
    if (!option->choices.empty() &&
        std::find(option->choices.begin(), option->choices.end(), out.algorithm) == option->choices.end()) {
      const std::string suggestion = closest_match(out.algorithm, option->choices);
      throw InputError(fmt::format("{}: solver {} has no algorithm '{}'{}; expected one of {}", where, out.plugin,
                                   out.algorithm,
                                   suggestion.empty() ? "" : fmt::format(" (did you mean '{}'?)", suggestion),
                                   fmt::join(option->choices, ", ")));
    }
  }
  return out;
}

std::vector<SolverSpec> checked_solvers(const PluginRegistry& registry,
                                        const std::vector<std::pair<std::string, std::string>>& specs) {
  std::vector<SolverSpec> solvers;
  for (const auto& [spec, where] : specs) {
    for (const SolverSpec& earlier : solvers)
      if (earlier.spec == spec) throw InputError(fmt::format("{}: solver '{}' is listed twice", where, spec));
    solvers.push_back(parse_spec(registry, spec, where));
  }
  return solvers;
}

SolverSettings command_line_solver_options(const std::vector<std::string>& texts, SpecPlaces& places) {
  SolverSettings out;
  for (const std::string& text : texts) {
    const auto equals = text.find('=');
    const auto colon = equals == std::string::npos ? std::string::npos : text.rfind(':', equals);
    if (equals == std::string::npos || colon == std::string::npos || colon == 0 || colon + 1 == equals)
      throw OptionError(fmt::format("--solver-opt: '{}' is not of the form SOLVER:key=value (e.g. nlopt:mma:maxeval=500)",
                                    text));
    const std::string spec = text.substr(0, colon), where = fmt::format("--solver-opt {}", text);
    places.emplace(spec, where);
    out.push_back({spec, {{text.substr(colon + 1, equals - colon - 1), text.substr(equals + 1), where}}});
  }
  return out;
}

void check_solver_option_keys(const PluginRegistry& registry, const SpecPlaces& places,
                              const std::vector<SolverSpec>& solvers) {
  for (const auto& [spec, where] : places) {
    bool listed = false;
    for (const SolverSpec& solver : solvers) listed = listed || solver.spec == spec || solver.plugin == spec;
    if (!listed) parse_spec(registry, spec, where);
  }
}

OptionList merged_solver_options(const SolverSpec& solver, const std::vector<const SolverSettings*>& layers) {
  OptionList merged;
  if (!solver.algorithm.empty()) merge(merged, {"algorithm", solver.algorithm, fmt::format("solver {}", solver.spec)});
  for (const SolverSettings* layer : layers) {
    for (const auto& [spec, options] : *layer)
      if (spec == solver.plugin && spec != solver.spec)
        for (const Setting& setting : options) merge(merged, setting);
    for (const auto& [spec, options] : *layer)
      if (spec == solver.spec)
        for (const Setting& setting : options) merge(merged, setting);
  }
  return merged;
}

std::shared_ptr<void> validated(const OptionList& settings, const std::string& where, const PluginFactory& create) {
  try {
    return create(assignments(settings));
  } catch (const PluginError& e) {
    throw PluginError(fmt::format("{}: {}", where, e.what()));
  } catch (const OptionError& e) {
    OptionList prefix;
    for (const Setting& setting : settings) {
      prefix.push_back(setting);
      try {
        create(assignments(prefix));
      } catch (const OptionError& inner) {
        throw OptionError(fmt::format("{}: {}", setting.where, inner.what()));
      }
    }
    throw OptionError(fmt::format("{}: {}", where, e.what()));
  }
}

void plan_jobs(Plan& plan, const SolverSettings& file_options, const SolverSettings& command_line_options,
               const PluginRegistry& registry) {
  for (std::size_t c = 0; c < plan.cases.size(); ++c)
    for (std::size_t v = 0; v < plan.solvers.size(); ++v) {
      const SolverSpec& solver = plan.solvers[v];
      const OptionList merged =
          merged_solver_options(solver, {&file_options, &plan.cases[c].solver_options, &command_line_options});
      plan.keep["solver " + solver.plugin] =
          validated(merged, fmt::format("{}: solver {}", plan.cases[c].where, solver.spec),
                    [&](const OptionAssignments& o) {
                      return std::shared_ptr<void>(registry.create_solver(solver.plugin, o));
                    });
      plan.jobs.push_back({c, v, assignments(merged)});
    }
}

}  // namespace cfw::bench
