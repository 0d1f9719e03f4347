#include "composed_objective.hpp"
#include "design_space.hpp"

#include <cfw/boundary.hpp>
#include <cfw/error.hpp>
#include <cfw/optimization.hpp>
#include <cfw/problem.hpp>
#include <cfw/reactions.hpp>
#include <cfw/registry_objectives.hpp>

#include <Eigen/QR>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

namespace cfw {

namespace {
double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void add_counts(EvaluationCounts& to, const EvaluationCounts& from) {
  to.objective += from.objective;
  to.gradient += from.gradient;
  to.hessian += from.hessian;
  to.constraints += from.constraints;
  to.jacobian += from.jacobian;
}

// Progress means an objective below the start's by more than round-off.
bool below(double objective, double start_objective) {
  return objective < start_objective - 1e-12 * std::max(1.0, std::abs(start_objective));
}

// What the kernel adds to the solver's message when it overrules it.
std::string overruled(SolverStatus status, const Certificate& certificate, double start_objective, double objective) {
  if (status == SolverStatus::stalled)
    return fmt::format(" cfw: not converged: the objective {:.9g} is not below the start's {:.9g} (no progress).",
                       objective, start_objective);
  return fmt::format(" cfw: not converged: the certificate does not certify this point ({}).", certificate.describe());
}

// The solver was stopped by Problem past the time limit: report the best point evaluated.
SolverResult stopped_at_time_limit(const Problem& problem, double time_limit) {
  SolverResult result;
  result.status = SolverStatus::time_limit;
  result.backend_status = "cfw_time_limit";
  result.message = fmt::format(
      "stopped by cfw at the time limit of {} s: the best point evaluated (feasible first) is reported", time_limit);
  result.x = problem.best_point().size() > 0 ? problem.best_point() : problem.start();
  return result;
}

// Throws PluginError unless the solver's point has the problem's size and is finite.
void check_point(const SolverResult& result, const Problem& problem, const std::string& solver_plugin) {
  if (result.x.size() != problem.variable_count())
    throw PluginError(fmt::format("{}: solve returned a point of size {}, expected {}", solver_plugin, result.x.size(),
                                  problem.variable_count()));
  for (Index i = 0; i < result.x.size(); ++i)
    if (!std::isfinite(result.x[i]))
      throw PluginError(
          fmt::format("{}: solve returned a point with a non-finite entry {} ({})", solver_plugin, i, result.x[i]));
}

// The identity parametrisation phi = x of `original` (free, unconstrained).
Parametrisation identity_parametrisation(const Vector& original) {
  const Index n = original.size();
  const double infinity = std::numeric_limits<double>::infinity();
  Parametrisation identity;
  identity.map.resize(n, n);
  identity.map.setIdentity();
  identity.offset = Vector::Zero(n);
  identity.lower = Vector::Constant(n, -infinity);
  identity.upper = Vector::Constant(n, infinity);
  identity.linear = {Matrix(0, n), Vector(0), Vector(0), {}};
  identity.start = original;
  for (Index k = 0; k < n; ++k) identity.variable_names.push_back(fmt::format("phi{}", k + 1));
  return identity;
}

// z of the robot as given, for a model whose start is not it (a density model's uniform start):
// a fresh instance of the objective, which works on phi, at the original's phi.
double objective_of_original(const PluginRegistry& registry, const OptimizationRequest& request,
                             const ReactionModel& reactions, const std::string& objective_name,
                             const std::string& objective_plugin) {
  const Vector original = request.robot.inertial_parameters();
  const Parametrisation identity = identity_parametrisation(original);
  const auto objective = registry.create_objective(objective_name, request.objective_options);
  const RegistryObjectives factory(registry);  // valid until prepare() returns
  call_plugin(objective_plugin, "use_factory", [&] { objective->use_factory(factory); });
  call_plugin(objective_plugin, "prepare", [&] { objective->prepare(reactions); });
  call_plugin(objective_plugin, "update_working_set",
              [&] { return objective->update_working_set(Problem::start_point(identity, *objective, original)); });
  const Problem problem(identity, *objective, objective_plugin, original);
  return problem.objective(problem.with_auxiliary_start(original));
}

}  // namespace

SolverStatus judged_status(SolverStatus claimed, const Certificate& certificate, double start_objective,
                           double objective) {
  if (!is_success(claimed)) return claimed;
  if (certificate.certified()) return SolverStatus::converged;
  if (!below(objective, start_objective)) return SolverStatus::stalled;
  return certificate.terms_given ? SolverStatus::uncertified : claimed;
}

bool OptimizationResult::all_realizable() const {
  for (const auto& link : links)
    if (!link.realizability.realizable()) return false;
  return true;
}

void check_capabilities(const Problem& problem, const SolverCapabilities& can, const std::string& solver) {
  Index bounded = 0, linear = 0, nonlinear = 0, equalities = 0;
  for (Index i = 0; i < problem.variable_count(); ++i)
    bounded += std::isfinite(problem.lower()[i]) || std::isfinite(problem.upper()[i]);
  for (Index r = 0; r < problem.linear_count(); ++r)
    (problem.linear_lower()[r] == problem.linear_upper()[r] ? equalities : linear) += 1;
  for (Index r = 0; r < problem.nonlinear_count(); ++r)
    (problem.nonlinear_lower()[r] == problem.nonlinear_upper()[r] ? equalities : nonlinear) += 1;
  const auto refuse = [&](Index count, const char* what) {
    throw OptionError(fmt::format("solver {} cannot take {}: this problem has {}{}", solver, what, count,
                                  can.hint.empty() ? "" : "; " + can.hint));
  };
  if (can.dense && problem.variable_count() > kDenseVariableLimit)
    throw OptionError(fmt::format("solver {} keeps dense matrices over its variables and takes at most {} of them (the "
                                  "size limit for dense solvers); this problem has {}: use ipopt (lifted, sparse) or "
                                  "nlopt.algorithm=mma",
                                  solver, kDenseVariableLimit, problem.variable_count()));
  if (bounded > 0 && !can.bounds) refuse(bounded, "bounds on the variables");
  if (linear > 0 && !can.linear_inequalities) refuse(linear, "linear inequality constraints");
  if (nonlinear > 0 && !can.nonlinear_inequalities) refuse(nonlinear, "nonlinear inequality constraints");
  if (equalities > 0 && !can.equalities) refuse(equalities, "equality constraints");
}

LoadedPlugins load_plugins(const PluginRegistry& registry, const OptimizationRequest& request) {
  LoadedPlugins plugins;
  const std::string objective_name = evaluated_objective(registry, request);
  plugins.model = registry.create_model(request.model, request.model_options);
  plugins.objective = registry.create_objective(objective_name, request.objective_options);
  plugins.solver = registry.create_solver(request.solver, request.solver_options);
  plugins.entries = {registry.find(PluginKind::model, request.model),
                     registry.find(PluginKind::objective, objective_name),
                     registry.find(PluginKind::solver, request.solver)};
  plugins.model_plugin = plugin_label(PluginKind::model, request.model, plugins.entries[0].file);
  plugins.objective_plugin = plugin_label(PluginKind::objective, objective_name, plugins.entries[1].file);
  plugins.solver_plugin = plugin_label(PluginKind::solver, request.solver, plugins.entries[2].file);
  return plugins;
}

Parametrisation parametrise(Model& model, const std::string& model_plugin, const Robot& robot) {
  Parametrisation parametrisation = call_plugin(model_plugin, "parametrise", [&] { return model.parametrise(robot); });
  validate(parametrisation, model_plugin);
  return parametrisation;
}

DesignSpace design_space(const Parametrisation& model_parametrisation, const ReactionModel& reactions,
                         const Vector& original_parameters) {
  DesignSpace space{model_parametrisation, pin_insensitive_directions(model_parametrisation, reactions), {}, {}, {}};
  space.solved = space.reduction ? reduce(space.model, *space.reduction) : space.model;
  space.start = nearest_design(space.model, original_parameters);
  // In reduced variables the start is a step from the reduction's origin (the model's start).
  space.solver_start = space.reduction ? Vector(space.reduction->basis.completeOrthogonalDecomposition().solve(
                                             space.start.x - space.reduction->origin))
                                       : space.start.x;
  return space;
}

Index DesignSpace::pinned_directions() const {
  return reduction ? reduction->basis.rows() - reduction->basis.cols() : 0;
}

Vector DesignSpace::model_point(const Vector& x) const {
  const Index solved_count = solved.variable_count();
  const Index auxiliaries = x.size() - solved_count;
  Vector point(model.variable_count() + auxiliaries);
  point << (reduction ? reduction->expand(x.head(solved_count)) : Vector(x.head(solved_count))), x.tail(auxiliaries);
  return point;
}

SolverSummary solve_once(Solver& solver, const std::string& solver_plugin, Problem& problem, const SolveLimits& limits) {
  problem.reset_counts();
  const auto solve_start = std::chrono::steady_clock::now();
  if (limits.seconds > 0) problem.set_time_limit(limits.limit, limits.stop);
  SolverSummary summary;
  problem.set_observer(limits.on_evaluation);
  try {
    static_cast<SolverResult&>(summary) = call_plugin(solver_plugin, "solve", [&] { return solver.solve(problem); });
  } catch (const TimeLimitReached&) {
  }
  problem.set_observer({});
  problem.rethrow_fault();  // an objective's fault that the solver caught and did not pass on
  const auto unlimited = std::chrono::steady_clock::time_point::max();
  problem.set_time_limit(unlimited, unlimited);  // the results below are evaluated in full
  if (problem.time_limit_reached()) static_cast<SolverResult&>(summary) = stopped_at_time_limit(problem, limits.seconds);
  summary.seconds = seconds_since(solve_start);
  summary.evaluations = problem.counts();
  check_point(summary, problem, solver_plugin);
  return summary;
}

void solve_screened(SolverSummary& summary, std::optional<Problem>& problem, Objective& objective,
                    const std::string& objective_plugin, const Parametrisation& parametrisation,
                    const std::function<SolverSummary(Problem&)>& solve) {
  summary.working_set_rows.push_back(problem->nonlinear_count());
  const Index m = problem->model_variable_count();
  bool settled = false;
  while (is_success(summary.status)) {
    if (!call_plugin(objective_plugin, "update_working_set", [&] { return objective.update_working_set(summary.x); })) {
      settled = true;
      break;
    }
    // The grown working set (also when the round limit ends the loop: z and the violation are
    // then evaluated on the objective's current rows).
    problem.emplace(parametrisation, objective, objective_plugin, Vector(summary.x.head(m)));
    if (summary.working_set_rows.size() == kMaxScreeningRounds) break;
    SolverSummary round = solve(*problem);
    round.iterations += summary.iterations;
    round.seconds += summary.seconds;
    add_counts(round.evaluations, summary.evaluations);
    round.history.insert(round.history.begin(), summary.history.begin(), summary.history.end());
    round.working_set_rows = std::move(summary.working_set_rows);
    round.working_set_rows.push_back(problem->nonlinear_count());
    summary = std::move(round);
  }
  if (!settled && is_success(summary.status)) {
    summary.status = SolverStatus::iteration_limit;
    summary.message += fmt::format(" Screening: the working set still grew after {} rounds.", kMaxScreeningRounds);
  }
}

SolverStatus judge(SolverSummary& summary, Certificate& certificate, const Problem& problem, const Objective& objective,
                   const std::string& objective_plugin) {
  // The design at its tight auxiliary values (the smallest feasible ones: Objective::
  // auxiliary_start), so that z is the design's true objective and the epigraph rows hold,
  // whatever slack or violation the solver left in them; the certificate then judges the design.
  summary.x = problem.with_auxiliary_start(summary.x.head(problem.model_variable_count()));
  summary.constraint_violation = problem.constraint_violation(summary.x);
  summary.objective = problem.objective(summary.x);
  certificate = call_plugin(objective_plugin, "certificate_terms", [&] { return certify(problem, objective, summary.x); });
  check_certificate_contract(certificate, objective_plugin);
  const SolverStatus claimed = summary.status;
  summary.status = judged_status(claimed, certificate, summary.initial_objective, summary.objective);
  if (summary.status != claimed)
    summary.message += overruled(summary.status, certificate, summary.initial_objective, summary.objective);
  return claimed;
}

std::vector<LinkDesign> link_designs(const Model& model, const std::string& model_plugin, const Robot& robot,
                                     const Parametrisation& model_parametrisation, const Vector& model_x) {
  const Vector parameters = model_parametrisation.map * model_x + model_parametrisation.offset;
  std::vector<LinkDesign> links;
  for (Index i = 0; i < robot.joint_count(); ++i) {
    LinkDesign link;
    link.parameters = parameters.segment<10>(i * kLinkParameters);
    link.properties = mass_properties(link.parameters);
    link.point_masses = call_plugin(model_plugin, "point_masses", [&] { return model.point_masses(model_x, i); });
    for (const PointMass& mass : link.point_masses)
      if (!std::isfinite(mass.mass) || !mass.position.allFinite())
        throw PluginError(fmt::format("{}: point_masses returned a non-finite mass or position for link {}",
                                      model_plugin, i + 1));
    link.density = call_plugin(model_plugin, "density_field", [&] { return model.density_field(model_x, i); });
    if (link.density && (link.density->density.size() != static_cast<Index>(link.density->centres.size()) ||
                         !link.density->density.allFinite() || !(link.density->voxel_size > 0)))
      throw PluginError(fmt::format("{}: density_field returned {} densities for {} voxels of size {} for link {}",
                                    model_plugin, link.density->density.size(), link.density->centres.size(),
                                    link.density->voxel_size, i + 1));
    link.realizability = check_realizability(link.parameters, realizability_size(robot.links[i]));
    links.push_back(std::move(link));
  }
  return links;
}

OptimizationResult optimize(const PluginRegistry& registry, const OptimizationRequest& request) {
  const auto started = std::chrono::steady_clock::now();
  const Robot& robot = request.robot;
  require_same_joints(request.trajectory, robot.source, robot.joint_count());
  // Every plugin loaded (and every option validated, the objective's terms too) before any computation.
  const LoadedPlugins plugins = load_plugins(registry, request);
  const RegistryObjectives factory(registry);  // valid until prepare() returns
  call_plugin(plugins.objective_plugin, "use_factory", [&] { plugins.objective->use_factory(factory); });

  OptimizationResult result;
  result.plugins = plugins.entries;
  result.moment_mode = call_plugin(plugins.objective_plugin, "moment_mode", [&] { return plugins.objective->moment_mode(); })
                           .value_or(MomentMode::full);
  const auto setup_start = std::chrono::steady_clock::now();
  const ReactionModel reactions(robot, request.trajectory);
  const DesignSpace space =
      design_space(parametrise(*plugins.model, plugins.model_plugin, robot), reactions, robot.inertial_parameters());
  result.realizable_variant = call_plugin(plugins.model_plugin, "realizable_variant",
                                          [&] { return plugins.model->realizable_variant(); });
  result.start = space.start;
  result.pinned_directions = space.pinned_directions();
  // The objective works on the inertial parameters; the kernel composes it with the model's map.
  call_plugin(plugins.objective_plugin, "prepare", [&] { plugins.objective->prepare(reactions); });
  ComposedObjective solved(*plugins.objective, space.solved, plugins.objective_plugin);  // over the solved variables
  // A screening objective chooses its first working set at the start point, before the Problem
  // (which takes the Jacobian's pattern of the working set) exists.
  const bool screened = call_plugin(plugins.objective_plugin, "update_working_set", [&] {
    return solved.update_working_set(Problem::start_point(space.solved, solved, space.solver_start));
  });
  std::optional<Problem> problem;
  problem.emplace(space.solved, solved, plugins.objective_plugin, space.solver_start);
  result.setup_seconds = seconds_since(setup_start);
  result.variable_count = space.model.variable_count() + problem->variable_count() - problem->model_variable_count();

  check_capabilities(*problem,
                     call_plugin(plugins.solver_plugin, "capabilities", [&] { return plugins.solver->capabilities(); }),
                     request.solver);
  // The original design: the model's (equimomental) start with the objective's auxiliary start,
  // not projected onto the bounds as problem.start() is for the solvers.
  result.original_objective =
      result.start.model_start_is_original
          ? problem->objective(problem->with_auxiliary_start(space.solved.start))
          : objective_of_original(registry, request, reactions, plugins.entries[1].info.name, plugins.objective_plugin);
  result.start.objective = problem->objective(problem->start());

  // Solvers that keep to the time limit stop by themselves and report; a little later (10 % of
  // the limit, at most 0.5 s) cfw stops the others.
  SolveLimits limits;
  limits.seconds = request.time_limit;
  limits.limit = deadline_after(started, request.time_limit);
  limits.stop = deadline_after(limits.limit, std::min(0.1 * request.time_limit, 0.5));
  limits.on_evaluation = request.on_evaluation;
  const auto solve = [&](Problem& p) { return solve_once(*plugins.solver, plugins.solver_plugin, p, limits); };
  result.summary = solve(*problem);
  // Re-solved from the last point with the rows it violates added, until it violates none. The
  // reported point keeps the model variables solved for, with the auxiliaries the full problem
  // gives them there (the true peaks for `max`), feasible for every row.
  if (screened) solve_screened(result.summary, problem, solved, plugins.objective_plugin, space.solved, solve);
  if (result.summary.solver.empty()) result.summary.solver = request.solver;  // plugins may name their algorithm
  result.summary.initial_objective = result.start.objective;
  result.solver_status = judge(result.summary, result.certificate, *problem, solved, plugins.objective_plugin);
  result.optimized_objective = result.summary.objective;

  // The design in the model's own variables (undoing any pinning of flat directions).
  result.summary.x = space.model_point(result.summary.x);
  const Vector model_x = result.summary.x.head(space.model.variable_count());
  result.links = link_designs(*plugins.model, plugins.model_plugin, robot, space.model, model_x);
  result.optimized_robot = robot.with_inertial_parameters(space.model.map * model_x + space.model.offset);
  result.original_history = reaction_history(robot, request.trajectory);
  result.optimized_history = reaction_history(result.optimized_robot, request.trajectory);
  result.original_rms = rms_table(result.original_history);
  result.optimized_rms = rms_table(result.optimized_history);
  return result;
}

}  // namespace cfw
