// One optimisation end to end: regressor, model, objective, solver, and the design it returns
// re-evaluated through the direct Newton-Euler path. Used by `cfw run`, the tests and the bench.
#pragma once

#include <cfw/certificate.hpp>
#include <cfw/dynamics.hpp>
#include <cfw/model.hpp>
#include <cfw/problem.hpp>
#include <cfw/reactions.hpp>
#include <cfw/registry.hpp>
#include <cfw/registry_objectives.hpp>
#include <cfw/robot.hpp>
#include <cfw/solver.hpp>
#include <cfw/trajectory.hpp>

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace cfw {

// How the objective is evaluated during a solve (docs/performance.md).
//   regressor: the objective plugin on the precomputed reactions (Gram matrices): an evaluation
//     costs the same whatever the number of samples; exact gradients and Hessians.
//   direct: the objective's direct variant, the objective plugin `<objective>_direct`
//     (rms_direct: every evaluation reruns direct Newton-Euler over all samples on the design
//     robot, gradients are central finite differences, no Hessian: the way the paper's MATLAB
//     set-up works). For benchmarks and cross-checks.
enum class Evaluation { regressor, direct };

struct OptimizationRequest {
  Robot robot;
  Trajectory trajectory;
  std::string model, objective, solver;
  OptionAssignments model_options, objective_options, solver_options;
  Evaluation evaluation = Evaluation::regressor;  // see Evaluation (evaluated_objective)
  // Optional: called after each objective evaluation of the solve with the count so far and the
  // value (cfw run's progress line and --verbose trace). The solver's thread calls it.
  std::function<void(long evaluation, double value)> on_evaluation;
  // Wall-clock seconds for set-up and solve (0 = none). The solver is given what is left
  // (Problem::seconds_left); past it Problem's evaluations throw TimeLimitReached and the result
  // is the best point evaluated, status time_limit (docs/errors.md, "Misbehaving plugins").
  double time_limit = 0;
};

std::string to_string(Evaluation evaluation);
// "regressor" or "direct"; throws OptionError naming `where` otherwise.
Evaluation parse_evaluation(const std::string& text, const std::string& where);

struct LinkDesign {
  LinkParameters parameters;
  MassProperties properties;
  std::vector<PointMass> point_masses;
  std::optional<DensityField> density;  // density models only
  Realizability realizability;
};

// A screened solve whose working set still grows after this many rounds is reported as not
// converged (iteration_limit); conformance checks hold objectives to it.
inline constexpr std::size_t kMaxScreeningRounds = 30;

// Where the solve starts, and how that relates to the robot as given (docs/plugins.md, "Start point").
// The model's start (equimomental to the original) when it is a feasible design; otherwise the
// feasible design whose inertial parameters are nearest to the original's: non-negative least
// squares on the per-link scaled parameters (mass / m, first moment / (m L), inertia / (m L^2),
// L^2 = tr(I_O) / 2m: the link's own scale), with the model's linear rows held at the original's
// values clamped into their limits. Free variables are split in two; upper bounds are applied
// after the fit.
struct StartPoint {
  Vector x;                               // model variables
  bool original_in_design_space = true;   // the start's parameters are the original's (kSameDesign)
  bool model_start = true;                // the model's start was feasible and is used (else the fit)
  bool model_start_is_original = true;    // the model's start has the original's parameters (kSameDesign)
  // Per link: |D (phi_start - phi_original)| / |D phi_original|, D the scaling above.
  std::vector<double> link_distance;
  // Per link, the start's mass properties against the original's: |c_start - c| (m) and
  // |I_start - I|_F / |I|_F of the inertias about each one's COM.
  std::vector<double> com_offset, inertia_difference;
  double objective = 0;                   // the objective there (optimize fills it)
};
// Relative parameter distance below which a fitted start counts as the original itself.
inline constexpr double kSameDesign = 1e-9;
StartPoint nearest_design(const Parametrisation& parametrisation, const Vector& original_parameters);

// The kernel's final status of a solve whose solver reported `summary.status` (README "Exit
// codes"): a claimed success is `converged` only when the certificate, where the objective
// offers one, certifies the point; otherwise `stalled` when the objective is not below the start
// objective, else `uncertified`. Without certificate terms the solver's claim stands unless the
// point is no better than the start (`stalled`). Other statuses pass unchanged.
SolverStatus judged_status(SolverStatus claimed, const Certificate& certificate, double start_objective,
                           double objective);

struct OptimizationResult {
  MomentMode moment_mode = MomentMode::full;  // the objective's (Objective::moment_mode), for the RMS tables
  Robot optimized_robot;
  double original_objective = 0;   // of the robot as given (at the model's start when that is equimomental)
  StartPoint start;                // where the solver started (objective: start.objective)
  SolverStatus solver_status = SolverStatus::failed;  // what the solver claimed; summary.status is the kernel's
  double optimized_objective = 0;  // at the solver's best point
  RmsTable original_rms, optimized_rms;               // direct Newton-Euler on each robot
  ReactionHistory original_history, optimized_history;
  std::vector<LinkDesign> links;
  Index variable_count = 0;     // the model's variables plus the objective's auxiliary ones
  Index pinned_directions = 0;  // flat directions held at the start point (pinned: no objective sees them)
  SolverSummary summary;
  Certificate certificate;  // of the solver's point, computed by the kernel (certificate.hpp)
  double setup_seconds = 0;  // regressor, model and objective preparation
  // The model's way to a realizable design, when it has one (Model::realizable_variant).
  std::optional<RealizableVariant> realizable_variant;
  std::vector<PluginEntry> plugins;  // model, objective and solver as loaded: file, version, SHA-256

  bool all_realizable() const;
};

// --- The steps of optimize(), in order; each can be used (and is tested) on its own, and the
// conformance checks (cfw/conformance.hpp) share the set-up.

// A request's three plugins, created with their options validated, before any computation. The
// objective is the evaluated one (evaluated_objective).
struct LoadedPlugins {
  std::shared_ptr<Model> model;
  std::shared_ptr<Objective> objective;
  std::shared_ptr<Solver> solver;
  std::vector<PluginEntry> entries;                           // model, objective, solver
  std::string model_plugin, objective_plugin, solver_plugin;  // plugin_label()s, for messages
};
LoadedPlugins load_plugins(const PluginRegistry& registry, const OptimizationRequest& request);

// The model's parametrisation of `robot`, validated (PluginError naming `model_plugin`).
Parametrisation parametrise(Model& model, const std::string& model_plugin, const Robot& robot);

// Refuses (OptionError) a problem the solver cannot take, naming `solver` and what the problem has.
void check_capabilities(const Problem& problem, const SolverCapabilities& can, const std::string& solver);

// The time limit of a solve (OptimizationRequest::time_limit): solvers are told `limit`, and
// Problem's evaluations throw past `stop`. `on_evaluation` observes the objective values of the
// solver's call (Problem::set_observer), numbered from 1, and none after it.
struct SolveLimits {
  double seconds = 0;  // 0: none
  std::chrono::steady_clock::time_point limit = std::chrono::steady_clock::time_point::max();
  std::chrono::steady_clock::time_point stop = std::chrono::steady_clock::time_point::max();
  Problem::Observer on_evaluation;
};
// One solve from problem.start(): the solver's result (or, stopped by cfw at the time limit, the
// best point evaluated), its point checked (PluginError naming `solver_plugin` when it is not
// finite or of the problem's size), with the evaluations and seconds the kernel measured.
SolverSummary solve_once(Solver& solver, const std::string& solver_plugin, Problem& problem, const SolveLimits& limits);
// Constraint screening (Objective::update_working_set): after a successful solve, the rows the
// point violates are added and the problem re-solved from it by `solve`, until the working set
// settles (else iteration_limit after kMaxScreeningRounds); `summary` becomes the rounds' total.
void solve_screened(SolverSummary& summary, std::optional<Problem>& problem, Objective& objective,
                    const std::string& objective_plugin, const Parametrisation& parametrisation,
                    const std::function<SolverSummary(Problem&)>& solve);
// The kernel's verdict on the solver's point: x at its tight auxiliaries (Objective::
// auxiliary_start), its violation and objective, the certificate (its contract checked) and the
// status judged_status gives against summary.initial_objective (the start's). Returns the
// status the solver claimed.
SolverStatus judge(SolverSummary& summary, Certificate& certificate, const Problem& problem, const Objective& objective,
                   const std::string& objective_plugin);
// Each link's design at the model's variables `model_x`: parameters, mass properties, the model's
// point masses and density field (PluginError naming `model_plugin` when they are not finite or
// do not fit), realizability.
std::vector<LinkDesign> link_designs(const Model& model, const std::string& model_plugin, const Robot& robot,
                                     const Parametrisation& model_parametrisation, const Vector& model_x);

// Throws InputError, OptionError or PluginError for set-up faults and misbehaving plugins (each
// call into a plugin goes through call_plugin or Problem, cfw/boundary.hpp); a solver that does
// not converge or reaches the time limit is reported in summary.status, not thrown.
OptimizationResult optimize(const PluginRegistry& registry, const OptimizationRequest& request);

// The objective plugin a request evaluates: request.objective, or with Evaluation::direct its
// direct variant `<objective>_direct`. Throws OptionError naming the objective when it has none.
std::string evaluated_objective(const PluginRegistry& registry, const OptimizationRequest& request);
// Throws as evaluated_objective, and OptionError when request.objective_options do not fit that
// plugin (e.g. an option of rms that rms_direct does not implement).
void check_direct_evaluation(const PluginRegistry& registry, const OptimizationRequest& request);

}  // namespace cfw
