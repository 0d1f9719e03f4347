// Conformance checks for plugins: what a third party runs on its own model, objective or solver
// before shipping it, and what tests/plugins_conformance.cpp runs on every in-tree plugin.
//
// Every check returns a Report: the list of what failed (plugin, check, message) and the measured
// derivative errors. Nothing asserts, and nothing throws for a plugin's fault: an exception thrown
// by the plugin under test is caught and becomes a finding.
//
//   const cfw::PluginRegistry registry({"build/lib/cfw/plugins"});
//   const cfw::conformance::Report report =
//       cfw::conformance::check_plugin(registry, cfw::PluginKind::objective, "peak_moment");
//   std::cout << report.text();
//   return report.passed() ? 0 : 1;
//
// What is checked (see docs/sdk.md):
//  - info and descriptor: the name is [a-z][a-z0-9_]* and matches the file name
//    cfw_<kind>_<name>.so, the kind matches, version and summary are present; the descriptor's
//    handshake fields and factories agree with its kind (check_descriptor);
//  - options: names valid and unique, help text present, every default parses with its declared
//    type (an empty default marks a required option, allowed except for bool and choice), a
//    choice lists its choices and they contain the default;
//  - models: the parametrisation's sizes (map 10n rows, offset, bounds, start, linear rows and
//    names), the kernel's validate(), a start point equimomental to the robot, finite point masses;
//  - objectives: auxiliary and constraint sizes, finite values, repeatable evaluations, and the
//    gradient, Hessian (symmetric), constraint Jacobian and constraint Hessian against central
//    finite differences at the start point and at random points around it; a sparse constraint
//    Jacobian equal to the dense one (1e-10) with the same pattern at every point; at the same
//    points, certificate_terms equal to f at the point they are given for and below f at the
//    others, auxiliary_start feasible and minimal, update_working_set settling at a fixed point;
//  - solvers: on reference problems of known solution built from what the solver declares it can
//    take (bounds, linear inequalities, equalities, nonlinear inequalities), no exception, a
//    point of the problem's size, success, feasibility, and the known solution.
#pragma once

#include <cfw/model.hpp>
#include <cfw/objective.hpp>
#include <cfw/plugin.hpp>
#include <cfw/reactions.hpp>
#include <cfw/registry.hpp>
#include <cfw/robot.hpp>
#include <cfw/solver.hpp>
#include <cfw/trajectory.hpp>
#include <cfw/types.hpp>

#include <string>
#include <vector>

namespace cfw::conformance {

struct Finding {
  std::string plugin;   // e.g. "objective rms"
  std::string check;    // "info", "descriptor", "options", "create", "dimensions", "values",
                        // "gradient", "hessian", "constraint jacobian", "constraint hessian",
                        // "certificate", "auxiliary start", "working set", "solve"
  std::string message;  // what failed, with the numbers
};

// One derivative compared with central finite differences, over every point checked.
struct Measurement {
  std::string plugin;
  std::string quantity;           // "gradient", "hessian", "constraint jacobian", "constraint hessian"
  double max_relative_error = 0;  // see DerivativeSettings
  double tolerance = 0;
  Index points = 0;
};

struct Report {
  std::vector<Finding> findings;
  std::vector<Measurement> measurements;

  bool passed() const { return findings.empty(); }
  void add(const std::string& plugin, const std::string& check, const std::string& message);
  void append(const Report& other);
  // Findings that name this check (for tests).
  std::vector<Finding> find(const std::string& check) const;
  // One line per finding ("FAIL plugin [check]: message") and per measurement ("ok ...").
  std::string text() const;
};

// Each variable is measured on the scale s_i = max(|x_i|, minimum_scale). Central differences use
// the step h_i = step * s_i; random points are x_i + spread * s_i * u, u uniform in [-1, 1]; every
// point is then moved two steps inside the bounds where there is room. The relative error of a
// derivative at a point is max|analytic - numeric| / max(max|analytic|, max|numeric|, floor), the
// maxima taken over the whole gradient or matrix, and for the constraint Jacobian over each row
// (rows may carry different units); Measurement::max_relative_error is the largest over the points.
struct DerivativeSettings {
  double step = 1e-6;
  double minimum_scale = 1e-2;
  double tolerance = 1e-5;
  double floor = 1e-8;       // absolute scale below which differences count as zero
  Index random_points = 3;   // points around the start, besides the start itself
  double spread = 0.2;
  unsigned seed = 1;
};

struct Settings {
  Robot robot = default_robot();
  Trajectory trajectory;            // empty: eq. (28) over `samples` samples
  Index samples = 101;
  std::string model = "sevenpoint";  // the model objectives are checked on (check_plugin)
  OptionAssignments model_options;
  DerivativeSettings derivatives;
  std::vector<Vector> points;       // extra points for objectives (model variables, then auxiliary)
  double solver_tolerance = 1e-4;   // max |x - x*| on the solver reference problems
  double feasibility_tolerance = 1e-6;
};

// The plugin-name rule: a lower-case letter, then lower-case letters, digits and '_'.
bool valid_name(const std::string& name);

// Info and option table. `file`, when given, must be named cfw_<kind>_<name>.so.
Report check_info(const PluginInfo& info, PluginKind expected_kind, const std::string& file = "");
// The descriptor's handshake and factories, then check_info on what its info() returns.
Report check_descriptor(const PluginDescriptor& descriptor, PluginKind expected_kind);

// Calls model.parametrise(robot) and checks the result; `out` receives it when given.
Report check_model(const std::string& plugin, Model& model, const Robot& robot, Parametrisation* out = nullptr);

// Calls objective.prepare(reactions) (call use_factory() first if the objective needs one), then
// checks sizes, values and derivatives at the start point (parametrisation.start and the
// auxiliary start), `settings.derivatives.random_points` points around it and settings.points.
// `reactions` must have been built from `parametrisation`.
Report check_objective(const std::string& plugin, Objective& objective, const ReactionModel& reactions,
                       const Parametrisation& parametrisation, const Settings& settings = {});
// Derivatives only, of a prepared objective, at the given points (of its full size).
Report check_derivatives(const std::string& plugin, const Objective& objective, const std::vector<Vector>& points,
                         const DerivativeSettings& settings = {});

// Solves the reference problems that the solver's capabilities() admit.
Report check_solver(const std::string& plugin, Solver& solver, const Settings& settings = {});

// Everything for one plugin found by `registry`: info and options (with its file name), creation
// with `options`, then the kind's check. An objective is checked on settings.model, and gets an
// ObjectiveFactory of `registry` (for composite objectives).
Report check_plugin(const PluginRegistry& registry, PluginKind kind, const std::string& name,
                    const OptionAssignments& options = {}, const Settings& settings = {});

}  // namespace cfw::conformance
