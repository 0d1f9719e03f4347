// What `cfw run` and `cfw analyze` print and write: tables, JSON documents, per-sample CSV.
#pragma once

#include <cfw/optimization.hpp>
#include <cfw/registry.hpp>

#include <string>
#include <utility>
#include <vector>

namespace cfw::report {

// Table 2 (original vs optimized RMS per joint, and z), Table 3, solver summary, realizability.
std::string run_text(const OptimizationRequest& request, const OptimizationResult& result);
std::string run_json(const OptimizationRequest& request, const OptimizationResult& result);
// Why a run is not converged (exit 4), in one line; names the status the kernel gave instead of
// the solver's claim, and a solver or option to try.
std::string not_converged_text(const OptimizationRequest& request, const OptimizationResult& result);

std::string analysis_text(const Robot& robot, const Trajectory& trajectory, const RmsTable& rms);
std::string analysis_json(const Robot& robot, const Trajectory& trajectory, const RmsTable& rms);

// Per-sample reactions: time, then per joint the wrench in F_i, |f|, |n|, |n_c|, drive effort.
// plot.cpp reads this layout back (cfw plot): change both together.
std::string reactions_csv(const Robot& robot, const Trajectory& trajectory, const ReactionHistory& history);

// One plugin: kind, name, version, summary, file, what it shadows, and every option with its type,
// default, help and allowed values (cfw plugins lists these; cfw describe NAME prints one).
std::string plugin_text(const PluginEntry& entry);
// Then each file that could not be loaded, as "failed FILE" and the reason.
std::string plugins_text(const PluginSurvey& survey, const std::vector<std::string>& directories);

}  // namespace cfw::report
