#include "observed_objective.hpp"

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
// Refuses a problem the solver cannot take, naming what it has.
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

// The solver was stopped by Problem past the time limit: report the best point evaluated.
static void report_time_limit(SolverSummary& summary, const Problem& problem, double time_limit) {
  summary.status = SolverStatus::time_limit;
  summary.backend_status = "cfw_time_limit";
  summary.message = fmt::format("stopped by cfw at the time limit of {} s: the best point evaluated (feasible first) is reported",
                                time_limit);
  summary.x = problem.best_point().size() > 0 ? problem.best_point() : problem.start();
}

// z of the robot as given, for a model whose start is not it (a density model's uniform start):
// a fresh instance of the objective, which works on phi, at the original's phi (the identity
// parametrisation phi = x).
static double objective_of_original(const PluginRegistry& registry, const OptimizationRequest& request,
                                    const Regressor& regressor, const std::string& objective_name,
                                    const std::string& objective_plugin) {
  const Vector original = request.robot.inertial_parameters();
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
  const auto objective = registry.create_objective(objective_name, request.objective_options);
  const RegistryObjectives factory(registry);  // must outlive prepare()
  call_plugin(objective_plugin, "use_factory", [&] { objective->use_factory(factory); });
  const ReactionModel reactions(regressor);
  call_plugin(objective_plugin, "prepare", [&] { objective->prepare(reactions); });
  call_plugin(objective_plugin, "update_working_set",
              [&] { return objective->update_working_set(Problem::start_point(identity, *objective, original)); });
  const Problem problem(identity, *objective, objective_plugin, original);
  return problem.objective(problem.with_auxiliary_start(original));
}

OptimizationResult optimize(const PluginRegistry& registry, const OptimizationRequest& request) {
  const auto started = std::chrono::steady_clock::now();
  const Robot& robot = request.robot;
  require_same_joints(request.trajectory, robot.source, robot.joint_count());
  // Load every plugin (and validate every option) before any computation.
  const std::string objective_name = evaluated_objective(registry, request);
  const auto model = registry.create_model(request.model, request.model_options);
  const auto objective = registry.create_objective(objective_name, request.objective_options);
  const auto solver = registry.create_solver(request.solver, request.solver_options);
  const PluginEntry model_entry = registry.find(PluginKind::model, request.model);
  const PluginEntry objective_entry = registry.find(PluginKind::objective, objective_name);
  const std::string model_plugin = plugin_label(PluginKind::model, request.model, model_entry.file);
  const std::string objective_plugin = plugin_label(PluginKind::objective, objective_name, objective_entry.file);
  const std::string solver_plugin =
      plugin_label(PluginKind::solver, request.solver, registry.find(PluginKind::solver, request.solver).file);
  const RegistryObjectives factory(registry);  // must outlive prepare()
  call_plugin(objective_plugin, "use_factory", [&] { objective->use_factory(factory); });

  OptimizationResult result;
  result.plugins = {model_entry, objective_entry, registry.find(PluginKind::solver, request.solver)};
  result.moment_mode = call_plugin(objective_plugin, "moment_mode", [&] { return objective->moment_mode(); })
                           .value_or(MomentMode::full);
  const auto setup_start = std::chrono::steady_clock::now();
  const Regressor regressor(robot, request.trajectory);
  const Parametrisation model_parametrisation =
      call_plugin(model_plugin, "parametrise", [&] { return model->parametrise(robot); });
  validate(model_parametrisation, model_plugin);
  result.realizable_variant = call_plugin(model_plugin, "realizable_variant", [&] { return model->realizable_variant(); });
  const ReactionModel reactions(regressor);
  const std::optional<Reduction> reduction = pin_insensitive_directions(model_parametrisation, reactions);
  const Parametrisation parametrisation = reduction ? reduce(model_parametrisation, *reduction) : model_parametrisation;
  result.start = nearest_design(model_parametrisation, robot.inertial_parameters());
  // In reduced variables the start is a step from the reduction's origin (the model's start).
  const Vector solver_start =
      reduction ? Vector(reduction->basis.completeOrthogonalDecomposition().solve(result.start.x - reduction->origin))
                : result.start.x;
  // The objective works on the inertial parameters; the kernel composes it with the model's map.
  call_plugin(objective_plugin, "prepare", [&] { objective->prepare(reactions); });
  ObservedObjective observed(*objective, request.on_evaluation);
  ComposedObjective solved(observed, parametrisation, objective_plugin);  // over the model's variables
  // A screening objective chooses its first working set at the start point, before the Problem
  // (which takes the Jacobian's pattern of the working set) exists.
  const bool screened = call_plugin(objective_plugin, "update_working_set", [&] {
    return solved.update_working_set(Problem::start_point(parametrisation, solved, solver_start));
  });
  std::optional<Problem> problem;
  problem.emplace(parametrisation, solved, objective_plugin, solver_start);
  result.setup_seconds = seconds_since(setup_start);
  result.variable_count = model_parametrisation.variable_count() + problem->variable_count() - problem->model_variable_count();

  check_capabilities(*problem, call_plugin(solver_plugin, "capabilities", [&] { return solver->capabilities(); }),
                     request.solver);
  // The original design: the model's (equimomental) start with the objective's auxiliary start,
  // not projected onto the bounds as problem.start() is for the solvers.
  const Vector original_x = problem->with_auxiliary_start(parametrisation.start);
  const double original = result.start.model_start_is_original
                              ? problem->objective(original_x)
                              : objective_of_original(registry, request, regressor, objective_name, objective_plugin);
  result.start.objective = problem->objective(problem->start());
  // Solvers that keep to the time limit stop by themselves and report; a little later (10 % of
  // the limit, at most 0.5 s) cfw stops the others.
  const auto limit = deadline_after(started, request.time_limit);
  const auto stop = deadline_after(limit, std::min(0.1 * request.time_limit, 0.5));
  const auto solve_round = [&] {
    problem->reset_counts();
    const auto solve_start = std::chrono::steady_clock::now();
    if (request.time_limit > 0) problem->set_time_limit(limit, stop);
    SolverSummary summary;
    observed.observe(true);
    try {
      summary = call_plugin(solver_plugin, "solve", [&] { return solver->solve(*problem); });
    } catch (const TimeLimitReached&) {
      summary = {};
      summary.initial_objective = original;
    }
    observed.observe(false);
    problem->rethrow_fault();  // an objective's fault that the solver caught and did not pass on
    const auto unlimited = std::chrono::steady_clock::time_point::max();
    problem->set_time_limit(unlimited, unlimited);  // the results below are evaluated in full
    if (problem->time_limit_reached()) report_time_limit(summary, *problem, request.time_limit);
    summary.seconds = seconds_since(solve_start);
    summary.evaluations = problem->counts();
    if (summary.x.size() != problem->variable_count())
      throw PluginError(fmt::format("{}: solve returned a point of size {}, expected {}", solver_plugin,
                                    summary.x.size(), problem->variable_count()));
    for (Index i = 0; i < summary.x.size(); ++i)
      if (!std::isfinite(summary.x[i]))
        throw PluginError(fmt::format("{}: solve returned a point with a non-finite entry {} ({})", solver_plugin, i,
                                      summary.x[i]));
    return summary;
  };
  result.summary = solve_round();
  if (screened) {
    // Re-solve from the last point with the rows it violates added, until it violates none.
    // The reported point keeps the model variables solved for, with the auxiliaries the full
    // problem gives them there (below: the true peaks for `max`), feasible for every row.
    const double initial = result.summary.initial_objective;
    result.summary.working_set_rows.push_back(problem->nonlinear_count());
    const Index m = problem->model_variable_count();
    bool settled = false;
    while (is_success(result.summary.status)) {
      if (!call_plugin(objective_plugin, "update_working_set",
                       [&] { return solved.update_working_set(result.summary.x); })) {
        settled = true;
        break;
      }
      // The grown working set (also when the round limit ends the loop: z and the violation
      // below are evaluated on the objective's current rows).
      problem.emplace(parametrisation, solved, objective_plugin, Vector(result.summary.x.head(m)));
      if (result.summary.working_set_rows.size() == kMaxScreeningRounds) break;
      SolverSummary round = solve_round();
      round.initial_objective = initial;
      round.iterations += result.summary.iterations;
      round.seconds += result.summary.seconds;
      add_counts(round.evaluations, result.summary.evaluations);
      round.history.insert(round.history.begin(), result.summary.history.begin(), result.summary.history.end());
      round.working_set_rows = std::move(result.summary.working_set_rows);
      round.working_set_rows.push_back(problem->nonlinear_count());
      result.summary = std::move(round);
    }
    if (!settled && is_success(result.summary.status)) {
      result.summary.status = SolverStatus::iteration_limit;
      result.summary.message += fmt::format(" Screening: the working set still grew after {} rounds.",
                                            kMaxScreeningRounds);
    }
  }
  if (result.summary.solver.empty()) result.summary.solver = request.solver;  // plugins may name their algorithm
  // The design at its tight auxiliary values (the smallest feasible ones: Objective::
  // auxiliary_start), so that z is the design's true objective and the epigraph rows hold,
  // whatever slack or violation the solver left in them; the certificate then judges the design.
  result.summary.x = problem->with_auxiliary_start(result.summary.x.head(problem->model_variable_count()));
  const Vector& x = result.summary.x;
  result.summary.constraint_violation = problem->constraint_violation(x);
  result.original_objective = original;
  result.optimized_objective = problem->objective(x);
  result.summary.objective = result.optimized_objective;
  result.certificate = call_plugin(objective_plugin, "certificate_terms", [&] { return certify(*problem, solved, x); });
  check_certificate_contract(result.certificate, objective_plugin);
  result.solver_status = result.summary.status;
  result.summary.status = judged_status(result.solver_status, result.certificate, result.start.objective,
                                        result.optimized_objective);
  if (result.summary.status != result.solver_status)
    result.summary.message +=
        overruled(result.summary.status, result.certificate, result.start.objective, result.optimized_objective);

  // Report the design in the model's own variables (undoing any pinning of flat directions).
  const Index reduced_count = problem->model_variable_count();
  const Vector model_x = reduction ? reduction->expand(x.head(reduced_count)) : Vector(x.head(reduced_count));
  Vector full_x(model_x.size() + x.size() - reduced_count);
  full_x << model_x, x.tail(x.size() - reduced_count);
  result.summary.x = full_x;
  result.pinned_directions = reduction ? reduction->basis.rows() - reduction->basis.cols() : 0;
  const Vector parameters = model_parametrisation.map * model_x + model_parametrisation.offset;
  for (Index i = 0; i < robot.joint_count(); ++i) {
    LinkDesign link;
    link.parameters = parameters.segment<10>(i * kLinkParameters);
    link.properties = mass_properties(link.parameters);
    link.point_masses = call_plugin(model_plugin, "point_masses", [&] { return model->point_masses(model_x, i); });
    for (const PointMass& mass : link.point_masses)
      if (!std::isfinite(mass.mass) || !mass.position.allFinite())
        throw PluginError(fmt::format("{}: point_masses returned a non-finite mass or position for link {}",
                                      model_plugin, i + 1));
    link.density = call_plugin(model_plugin, "density_field", [&] { return model->density_field(model_x, i); });
    if (link.density && (link.density->density.size() != static_cast<Index>(link.density->centres.size()) ||
                         !link.density->density.allFinite() || !(link.density->voxel_size > 0)))
      throw PluginError(fmt::format("{}: density_field returned {} densities for {} voxels of size {} for link {}",
                                    model_plugin, link.density->density.size(), link.density->centres.size(),
                                    link.density->voxel_size, i + 1));
    link.realizability = check_realizability(link.parameters, realizability_size(robot.links[i]));
    result.links.push_back(std::move(link));
  }
  result.optimized_robot = robot.with_inertial_parameters(parameters);
  result.original_history = reaction_history(robot, request.trajectory);
  result.optimized_history = reaction_history(result.optimized_robot, request.trajectory);
  result.original_rms = rms_table(result.original_history);
  result.optimized_rms = rms_table(result.optimized_history);
  return result;
}

}  // namespace cfw
