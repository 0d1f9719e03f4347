#include "report.hpp"

#include <cfw/error.hpp>
#include "outputs.hpp"
#include "summary_json.hpp"

#include <cfw/geometry.hpp>
#include <cfw/plugin.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

namespace cfw::report {

using nlohmann::json;

namespace {

json to_json(const Vector& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

json to_json(const Matrix3& m) {
  return json::array({{m(0, 0), m(0, 1), m(0, 2)}, {m(1, 0), m(1, 1), m(1, 2)}, {m(2, 0), m(2, 1), m(2, 2)}});
}

// A table cell: 4 decimals, but huge values and inf in short scientific form (a 1e150 N force
// printed with 4 decimals is 150 digits that no column holds).
std::string cell(double value) {
  return std::abs(value) < 1e12 ? fmt::format("{:.4f}", value) : fmt::format("{:.6g}", value);
}

std::string mode_name(MomentMode mode) { return mode == MomentMode::full ? "full" : "constraint"; }

const Vector& force_rms(const RmsTable& rms, MomentMode mode) {
  return mode == MomentMode::full ? rms.force : rms.force_constraint;
}
const Vector& moment_rms(const RmsTable& rms, MomentMode mode) {
  return mode == MomentMode::full ? rms.moment : rms.moment_constraint;
}

// "source, N samples over T s", or for a task set its tasks with their shares of the duty cycle.
std::string trajectory_line(const Trajectory& t) {
  if (t.tasks.empty())
    return fmt::format("trajectory  {}, {} samples over {:g} s\n", t.source, t.sample_count(),
                       t.time[t.sample_count() - 1] - t.time[0]);
  double total = 0;
  for (const Task& task : t.tasks) total += task.weight;
  std::string out = fmt::format("trajectory  {}, task set of {} samples; RMS values are over the duty cycle\n",
                                t.source, t.sample_count());
  for (const Task& task : t.tasks)
    out += fmt::format("  task {:<12} {:>7} samples over {:g} s, share {:.4g}\n", task.name, task.count,
                       t.time[task.first + task.count - 1] - t.time[task.first], task.weight / total);
  return out;
}

json trajectory_json(const Trajectory& t) {
  json document = {{"source", t.source}, {"samples", t.sample_count()}};
  if (!t.tasks.empty()) {
    json tasks = json::array();
    for (const Task& task : t.tasks)
      tasks.push_back({{"name", task.name}, {"first", task.first}, {"samples", task.count}, {"weight", task.weight}});
    document["tasks"] = tasks;
  }
  return document;
}

json certificate_json(const Certificate& c) {
  const auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"available", c.available},        {"certified", c.certified()},
          {"reason", c.reason},              {"objective", c.objective},
          {"lower_bound", finite(c.lower_bound)}, {"gap", finite(c.gap)},
          {"tolerance", kCertifiedGap},      {"stationarity", c.stationarity},
          {"complementarity", c.complementarity}, {"primal_infeasibility", c.primal_infeasibility},
          {"dual_residual", c.dual_residual}, {"active_constraints", c.active_constraints}};
}

// Which files ran: a plugin's name says little when another file may declare it.
json plugins_json(const std::vector<PluginEntry>& plugins) {
  json list = json::array();
  for (const PluginEntry& p : plugins)
    list.push_back({{"kind", to_string(p.info.kind)},
                    {"name", p.info.name},
                    {"version", printable(p.info.version)},
                    {"file", printable(p.file)},
                    {"sha256", p.sha256}});
  return list;
}

// A number, or "-" (text) and null (JSON) for a limit the file does not give.
std::string limit_text(double value) { return std::isfinite(value) ? fmt::format("{:.6g}", value) : "-"; }
json limit_json(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

// The robot line and the joint table: what each joint of the chain is in the robot file, and the
// joints of the file held off the chain.
std::string robot_text(const Robot& robot) {
  std::string out = fmt::format("robot       {} ({}), {} joints\n", robot.name, robot.source, robot.joint_count());
  out += fmt::format("{:>6}  {:<20} {:<20} {:<11} {:<20} {:>10} {:>10} {:>10}  {}\n", "joint", "name", "link", "type",
                     "axis", "lower", "upper", "velocity", "merged links");
  for (Index i = 0; i < robot.joint_count(); ++i) {
    const Link& link = robot.links[i];
    const FileJoint& joint = link.file_joint;
    out += fmt::format("{:>6}  {:<20} {:<20} {:<11} {:<20} {:>10} {:>10} {:>10}  {}\n", i + 1,
                       joint.name.empty() ? "-" : joint.name, link.name, joint.type,
                       fmt::format("{:.4g} {:.4g} {:.4g}", joint.axis.x(), joint.axis.y(), joint.axis.z()),
                       limit_text(joint.limits.lower), limit_text(joint.limits.upper), limit_text(joint.limits.velocity),
                       joint.merged.empty() ? "-" : fmt::format("{}", fmt::join(joint.merged, ", ")));
  }
  for (Index i = 0; i < robot.joint_count(); ++i)
    if (const auto& mimic = robot.links[i].mimic)
      out += fmt::format("mimic   joint {} = {:.6g} * joint {} + {:.6g} (the trajectory's column {} is ignored)\n", i + 1,
                         mimic->multiplier, mimic->leader + 1, mimic->offset, i + 1);
  for (const LockedJoint& locked : robot.locked)
    out += fmt::format("locked  {} = {:.6g} ({})\n", locked.name, locked.value, locked.reason);
  return out;
}

json robot_json(const Robot& robot) {
  json joints = json::array();
  for (Index i = 0; i < robot.joint_count(); ++i) {
    const Link& link = robot.links[i];
    const FileJoint& joint = link.file_joint;
    joints.push_back({{"index", i + 1},
                      {"name", joint.name},
                      {"link", link.name},
                      {"type", joint.type},
                      {"axis", to_json(Vector(joint.axis))},
                      {"lower", limit_json(joint.limits.lower)},
                      {"upper", limit_json(joint.limits.upper)},
                      {"velocity", limit_json(joint.limits.velocity)},
                      {"merged_links", joint.merged},
                      {"mimic", link.mimic ? json{{"leader", link.mimic->leader + 1},
                                                  {"multiplier", link.mimic->multiplier},
                                                  {"offset", link.mimic->offset}}
                                           : json(nullptr)}});
  }
  json locked = json::array();
  for (const LockedJoint& joint : robot.locked)
    locked.push_back({{"name", joint.name}, {"value", joint.value}, {"reason", joint.reason}});
  return {{"name", robot.name}, {"source", robot.source}, {"joints", robot.joint_count()},
          {"joint_table", joints}, {"locked_joints", locked}};
}

// What the robot loader and the limit check warned about (also printed on stderr).
json warnings_json(const Robot& robot, const Trajectory& trajectory) {
  std::vector<std::string> warnings = robot.warnings;
  for (const std::string& violation : joint_limit_violations(robot, trajectory))
    warnings.push_back(fmt::format("trajectory {}: {}", trajectory.source, violation));
  return warnings;
}

json rms_json(const RmsTable& rms, MomentMode mode) {
  return {{"force", to_json(force_rms(rms, mode))}, {"moment", to_json(moment_rms(rms, mode))}};
}

// The start line of the report, when the solver could not start from the robot as given.
std::string start_text(const OptimizationResult& result) {
  if (result.start.original_in_design_space) return "";
  const std::string from = result.start.model_start
                               ? "the model's start point"
                               : "the nearest feasible design (its bounds or limits exclude the original)";
  return fmt::format("start       the robot as given is not a design of this model: the solver starts from {};\n"
                     "            per link, relative inertial-parameter distance {:.4g},\n"
                     "            COM offset {:.4g} m, relative inertia (about the COM) difference {:.4g};\n"
                     "            objective there {:.4f} (the original's {:.4f})\n",
                     from, fmt::join(result.start.link_distance, " "), fmt::join(result.start.com_offset, " "),
                     fmt::join(result.start.inertia_difference, " "), result.start.objective,
                     result.original_objective);
}

json start_json(const OptimizationResult& result) {
  return {{"original_in_design_space", result.start.original_in_design_space},
          {"model_start", result.start.model_start},
          {"link_distance", result.start.link_distance},
          {"com_offset", result.start.com_offset},
          {"inertia_difference", result.start.inertia_difference},
          {"objective", result.start.objective}};
}

// The density table of a density model's design (empty for other models).
std::string density_text(const Robot& robot, const OptimizationResult& result) {
  std::string out;
  for (Index i = 0; i < robot.joint_count(); ++i) {
    const std::optional<DensityField>& field = result.links[i].density;
    if (!field) continue;
    if (out.empty())
      out = fmt::format("\nDensity field per link (voxels are solid cubes; filled: density above 1e-3 of {})\n"
                        "{:>10} {:>10} {:>9} {:>8} {:>8} {:>12} {:>10} {:>10}\n",
                        field->density_max > 0 ? "rho_max" : "the densest voxel", "link", "region", "voxel m",
                        "voxels", "filled", "max kg/m^3", "field kg", "kept kg");
    out += fmt::format("{:>10} {:>10} {:>9.4g} {:>8} {:>7.1f}% {:>12.6g} {:>10.6g} {:>10.6g}\n", robot.links[i].name,
                       field->region, field->voxel_size, field->voxel_count(), 100 * field->filled_share(),
                       field->voxel_count() > 0 ? field->density.maxCoeff() : 0.0, field->field_mass(),
                       field->kept_mass);
  }
  return out;
}

json density_json(const DensityField& field) {
  return {{"region", field.region},
          {"voxel_size", field.voxel_size},
          {"voxel_count", field.voxel_count()},
          {"filled_share", field.filled_share()},
          {"density_max", field.density_max},
          {"field_mass", field.field_mass()},
          {"kept_mass", field.kept_mass},
          {"largest_density", field.voxel_count() > 0 ? field.density.maxCoeff() : 0.0}};
}

// result.json's `solver`: the outcome of the solve (summary_json.hpp) with the solver's name,
// description and options, what it claimed, its point and its history.
json solver_json(const OptimizationRequest& request, const OptimizationResult& result) {
  const SolverSummary& s = result.summary;
  json history = json::array();
  for (const auto& record : s.history)
    history.push_back({{"iteration", record.iteration},
                       {"objective", record.objective},
                       {"constraint_violation", record.constraint_violation}});
  json solver = solve_json(s);
  solver.update({{"name", request.solver},
                 {"description", printable(s.solver)},
                 {"options", options_json(request.solver_options)},
                 {"solver_status", to_string(result.solver_status)},
                 {"x", to_json(s.x)},
                 {"history", history}});
  return solver;
}

}  // namespace

std::string not_converged_text(const OptimizationRequest& request, const OptimizationResult& result) {
  const SolverSummary& s = result.summary;
  if (s.status != SolverStatus::uncertified && s.status != SolverStatus::stalled)
    return fmt::format("solver {} did not converge ({})", request.solver, to_string(s.status));
  const std::string why = s.status == SolverStatus::stalled
                              ? fmt::format("its objective {:.9g} is not below the start's {:.9g}", s.objective,
                                            result.start.objective)
                              : fmt::format("the certificate does not certify it (gap {:.1e}, tolerance {:.0e})",
                                            result.certificate.gap, kCertifiedGap);
  // Ipopt (exact Hessians) certifies most often in tests/crosscheck_sweep.cpp; where even its point
  // is not certified the bound may be the weak side.
  const std::string hint = request.solver == "ipopt"
                               ? "a tighter tol does not help here; see docs/design.md, Certificates, for the known cases "
                                 "(e.g. max at 1001 samples certifies at 201)"
                               : "try --solver ipopt, whose optima certify most often";
  return fmt::format("solver {} reported {} ({}) but cfw does not accept it: {} ({}); {}", request.solver,
                     to_string(result.solver_status), s.backend_status, why, to_string(s.status), hint);
}

std::string run_text(const OptimizationRequest& request, const OptimizationResult& result) {
  const Robot& robot = request.robot;
  const MomentMode mode = result.moment_mode;
  std::string out = robot_text(robot);
  out += trajectory_line(request.trajectory);
  out += fmt::format("problem     model {} ({} variables{}), objective {} (moment={}), solver {}\n", request.model,
                     result.variable_count,
                     result.pinned_directions > 0
                         ? fmt::format(", {} directions that change no reaction held at the start", result.pinned_directions)
                         : "",
                     request.objective, mode_name(mode), request.solver);
  for (const PluginEntry& p : result.plugins)
    out += fmt::format("plugin      {} {} {}, {}, sha256 {}\n", to_string(p.info.kind), p.info.name,
                       printable(p.info.version), printable(p.file), p.sha256);
  out += start_text(result) + "\n";

  out += fmt::format("Table 2: RMS reaction force (N) and moment (N m, {}) per joint\n", mode_name(mode));
  out += fmt::format("{:>6} {:>14} {:>14} {:>14} {:>14}\n", "joint", "f original", "f optimized", "n original",
                     "n optimized");
  for (Index i = 0; i < robot.joint_count(); ++i)
    out += fmt::format("{:>6} {:>14} {:>14} {:>14} {:>14}\n", i + 1, cell(force_rms(result.original_rms, mode)[i]),
                       cell(force_rms(result.optimized_rms, mode)[i]), cell(moment_rms(result.original_rms, mode)[i]),
                       cell(moment_rms(result.optimized_rms, mode)[i]));
  out += fmt::format("{:>6} {:>14} {:>14}   (objective z: original, optimized)\n\n", "z",
                     cell(result.original_objective), cell(result.optimized_objective));

  out += "Table 3: optimized mass (kg), COM from O_{i+1} in F_{i+1} (m), inertia about the COM (kg m^2; Ixy.. are "
         "tensor entries)\n";
  out += fmt::format("{:>6} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}\n", "link", "m", "rx", "ry",
                     "rz", "Ixx", "Iyy", "Izz", "Ixy", "Iyz", "Ixz");
  for (Index i = 0; i < robot.joint_count(); ++i) {
    const MassProperties& p = result.links[i].properties;
    const Matrix3& I = p.inertia_com;
    out += fmt::format("{:>6} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}\n", i + 1, cell(p.mass),
                       cell(p.com.x()), cell(p.com.y()), cell(p.com.z()), cell(I(0, 0)), cell(I(1, 1)), cell(I(2, 2)),
                       cell(I(0, 1)), cell(I(1, 2)), cell(I(0, 2)));
  }
  out += density_text(robot, result);
  out += fmt::format("\nSet-up (regressor, model, objective): {:.4f} s\n", result.setup_seconds);
  out += "Solver\n" + result.summary.full();
  out += "Certificate\n  " + result.certificate.describe() + "\n";
  out += "\nRealizability of the optimized links\n";
  std::vector<std::string> unrealizable;
  for (Index i = 0; i < robot.joint_count(); ++i) {
    out += fmt::format("  {:<8} {}\n", robot.links[i].name, result.links[i].realizability.describe());
    if (!result.links[i].realizability.realizable()) unrealizable.push_back(robot.links[i].name);
  }
  if (!unrealizable.empty()) {
    out += fmt::format("warning: this optimum is not physically realizable ({}): no rigid body has these mass "
                       "properties.",
                       fmt::join(unrealizable, ", "));
    if (const auto& variant = result.realizable_variant)
      out += fmt::format(" --model-opt {}={} {}.", printable(variant->option), printable(variant->value),
                         printable(variant->description));
    out += "\n";
  }
  return out;
}

std::string run_json(const OptimizationRequest& request, const OptimizationResult& result) {
  const MomentMode mode = result.moment_mode;
  json links = json::array();
  for (std::size_t i = 0; i < result.links.size(); ++i) {
    const LinkDesign& link = result.links[i];
    json points = json::array();
    for (const auto& point : link.point_masses)
      points.push_back({{"mass", point.mass}, {"position", to_json(Vector(point.position))}});
    links.push_back({{"name", request.robot.links[i].name},
                     {"mass", link.properties.mass},
                     {"com", to_json(Vector(link.properties.com))},
                     {"inertia_com", to_json(link.properties.inertia_com)},
                     {"point_masses", points},
                     {"realizable", link.realizability.realizable()},
                     {"degenerate", link.realizability.degenerate()},
                     {"inertia_positive_definite", link.realizability.inertia_positive_definite},
                     {"triangle_inequality", link.realizability.triangle_inequality},
                     {"pseudo_inertia_psd", link.realizability.pseudo_inertia_psd},
                     {"principal_moments", to_json(Vector(link.realizability.principal_moments))}});
    if (link.density) links.back()["density"] = density_json(*link.density);
  }
  json document = {
      {"robot", robot_json(request.robot)},
      {"trajectory", trajectory_json(request.trajectory)},
      {"warnings", warnings_json(request.robot, request.trajectory)},
      {"model", {{"name", request.model}, {"options", options_json(request.model_options)}, {"variables", result.variable_count}}},
      {"objective", {{"name", request.objective}, {"options", options_json(request.objective_options)},
                     {"moment", mode_name(mode)}}},
      {"original", {{"objective", result.original_objective}, {"rms", rms_json(result.original_rms, mode)}}},
      {"start", start_json(result)},
      {"optimized",
       {{"objective", result.optimized_objective}, {"rms", rms_json(result.optimized_rms, mode)}, {"links", links}}},
      {"solver", solver_json(request, result)},
      {"certificate", certificate_json(result.certificate)},
      {"plugins", plugins_json(result.plugins)},
      // The only fields that differ between two runs of the same command (docs/commands.md, "Determinism").
      {"timings", {{"setup_seconds", result.setup_seconds}, {"solve_seconds", result.summary.seconds}}},
  };
  return outputs::json_text(document);
}

// ---- Link geometry (issue 13): shapes, volume, bounds, and whether the stated inertia fits ----

// The union's volume: exact for one shape that has one, else counted on voxels of 1/100 of the
// longest side of the bounding box (`voxel` says which; 0: exact).
struct GeometryVolume {
  double volume = 0, voxel = 0;
};
GeometryVolume geometry_volume(const LinkGeometry& geometry, const std::string& link) {
  if (geometry.shapes.size() == 1 && std::isfinite(geometry.shapes[0].volume())) return {geometry.shapes[0].volume(), 0};
  const double voxel = geometry.bounds().sizes().maxCoeff() / 100;
  return {voxelize(geometry, voxel, fmt::format("link '{}'", link)).volume(), voxel};
}

InertiaFit link_fit(const Link& link) {
  return check_inertia_fit(link.geometry, link_parameters(link.mass, link.com, link.inertia_com));
}

bool any_geometry(const Robot& robot) {
  return std::any_of(robot.links.begin(), robot.links.end(), [](const Link& link) { return !link.geometry.empty(); });
}

std::string geometry_text(const Robot& robot) {
  if (!any_geometry(robot)) return "";
  std::string out = "\nLink geometry (in each link frame) and whether the stated inertia can come from non-negative "
                    "mass inside it\n";
  for (const Link& link : robot.links) {
    if (link.geometry.empty()) {
      out += fmt::format("  {}: no geometry\n", printable(link.name));
      continue;
    }
    const GeometryVolume volume = geometry_volume(link.geometry, link.name);
    const Eigen::AlignedBox3d box = link.geometry.bounds();
    out += fmt::format("  {}: {} shape{} ({}), volume {}{:.4g} m^3, bounds [{:.4g} {:.4g} {:.4g}] .. [{:.4g} {:.4g} "
                       "{:.4g}] m: inertia {}\n",
                       printable(link.name), link.geometry.shapes.size(), link.geometry.shapes.size() == 1 ? "" : "s",
                       link.geometry.origin, volume.voxel > 0 ? "about " : "", volume.volume, box.min().x(),
                       box.min().y(), box.min().z(), box.max().x(), box.max().y(), box.max().z(),
                       link_fit(link).describe());
    for (const Shape& shape : link.geometry.shapes) out += "      " + printable(shape.describe()) + "\n";
  }
  return out;
}

json geometry_json(const Robot& robot) {
  json links = json::array();
  for (const Link& link : robot.links) {
    if (link.geometry.empty()) {
      links.push_back({{"link", link.name}, {"shapes", json::array()}});
      continue;
    }
    json shapes = json::array();
    for (const Shape& shape : link.geometry.shapes) {
      static const char* kinds[] = {"box", "cylinder", "sphere", "mesh"};
      json entry = {{"kind", kinds[static_cast<int>(shape.kind)]}, {"source", shape.source}, {"describe", shape.describe()}};
      if (std::isfinite(shape.volume())) entry["volume"] = shape.volume();
      if (shape.kind == Shape::Kind::mesh) entry["closed"] = shape.closed;
      shapes.push_back(entry);
    }
    const GeometryVolume volume = geometry_volume(link.geometry, link.name);
    const Eigen::AlignedBox3d box = link.geometry.bounds();
    const InertiaFit fit = link_fit(link);
    links.push_back({{"link", link.name},
                     {"origin", link.geometry.origin},
                     {"shapes", shapes},
                     {"volume", volume.volume},
                     {"volume_voxel", volume.voxel},
                     {"bounds", {{"min", to_json(Vector(box.min()))}, {"max", to_json(Vector(box.max()))}}},
                     {"inertia_fit",
                      {{"verdict", fit.describe()},
                       {"grid_residual", fit.residual},
                       {"ellipsoid_margin", fit.ellipsoid_margin},
                       {"grid_points", fit.grid_points},
                       {"grid_size", fit.grid_size}}}});
  }
  return links;
}

std::string analysis_text(const Robot& robot, const Trajectory& trajectory, const RmsTable& rms) {
  std::string out = robot_text(robot) + trajectory_line(trajectory) + "\n";
  out += "RMS over the trajectory: force |f| (N), moment |n| (N m, full and constraint part), drive effort\n";
  out += fmt::format("{:>6} {:>12} {:>12} {:>14} {:>12}\n", "joint", "f", "n full", "n constraint", "drive");
  for (Index i = 0; i < robot.joint_count(); ++i)
    out += fmt::format("{:>6} {:>12} {:>12} {:>14} {:>12}\n", i + 1, cell(rms.force[i]), cell(rms.moment[i]),
                       cell(rms.moment_constraint[i]), cell(rms.effort[i]));
  return out + geometry_text(robot);
}

std::string analysis_json(const Robot& robot, const Trajectory& trajectory, const RmsTable& rms) {
  json document = {
      {"robot", robot_json(robot)},
      {"trajectory", trajectory_json(trajectory)},
      {"warnings", warnings_json(robot, trajectory)},
      {"rms",
       {{"force", to_json(rms.force)},
        {"force_constraint", to_json(rms.force_constraint)},
        {"moment", to_json(rms.moment)},
        {"moment_constraint", to_json(rms.moment_constraint)},
        {"torque", to_json(rms.effort)}}},
  };
  if (any_geometry(robot)) document["geometry"] = geometry_json(robot);
  return outputs::json_text(document);
}

std::string reactions_csv(const Robot& robot, const Trajectory& trajectory, const ReactionHistory& history) {
  std::string out = "time";
  for (Index j = 1; j <= robot.joint_count(); ++j)
    out += fmt::format(",f{0}_x,f{0}_y,f{0}_z,n{0}_x,n{0}_y,n{0}_z,f{0},n{0},n{0}_constraint,drive{0}", j);
  out += "\n";
  for (Index s = 0; s < trajectory.sample_count(); ++s) {
    out += fmt::format("{:.17g}", trajectory.time[s]);
    for (Index j = 0; j < robot.joint_count(); ++j) {
      const Wrench& w = history.wrench[s][j];
      out += fmt::format(",{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}", w[0], w[1],
                         w[2], w[3], w[4], w[5], history.force(s, j), history.moment(s, j),
                         history.moment_constraint(s, j), history.effort(s, j));
    }
    out += "\n";
  }
  return out;
}

std::string plugin_text(const PluginEntry& entry) {
  const PluginInfo& info = entry.info;  // everything from the plugin printed through printable()
  std::string out = fmt::format("{} {} {}\n  {}\n  file: {}\n", to_string(info.kind), info.name, printable(info.version),
                                printable(info.summary), printable(entry.file));
  for (const auto& shadowed : entry.shadowed) out += fmt::format("  shadows: {}\n", printable(shadowed));
  for (const auto& option : info.options) {
    out += fmt::format("  option {} ({}, default {}): {}", printable(option.name), to_string(option.type),
                       option.default_value.empty() ? "\"\"" : printable(option.default_value), printable(option.help));
    if (!option.choices.empty()) out += printable(fmt::format(" [{}]", fmt::join(option.choices, "|")));
    if (const std::string range = to_string(option.range); !range.empty()) out += "; range " + range;
    out += "\n";
  }
  if (!info.native_option_prefix.empty())
    out += fmt::format("  option {}.<name>: passed through to the back-end\n", printable(info.native_option_prefix));
  return out;
}

std::string plugins_text(const PluginSurvey& survey, const std::vector<std::string>& directories) {
  std::string out = fmt::format("plugin search path: {}\n", printable(fmt::format("{}", fmt::join(directories, ":"))));
  for (const auto& entry : survey.plugins) out.append("\n").append(plugin_text(entry));
  for (const auto& failure : survey.failures)
    out += fmt::format("\nfailed {}\n  {}\n", printable(failure.file), printable(failure.reason));
  return out;
}

}  // namespace cfw::report
