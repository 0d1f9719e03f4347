// Trajectory files: YAML (cycloidal, quintic, via, a CSV file to smooth, task sets) and the entry
// point load_trajectory, which reads CSV files through trajectory_csv.cpp.
#include "memory.hpp"
#include "trajectory_csv.hpp"

#include <cfw/error.hpp>
#include <cfw/io.hpp>
#include <cfw/spline.hpp>
#include <cfw/trajectory.hpp>
#include <cfw/yaml.hpp>

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <string_view>

namespace cfw {

namespace {

using detail::load_csv_trajectory;
using detail::read_csv_trajectory;

std::string field_name(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

// More would not fit in memory (the reactions keep several numbers per sample and joint).
constexpr Index kMaxSamples = 1000000;

// Numbers kept per sample and joint: the motion (q, qd, qdd), and its reactions when analysed
// (the wrench and five magnitudes, ReactionHistory).
constexpr double kNumbersPerSampleAndJoint = 14;

Index read_samples(const yaml::Context& c, const YAML::Node& root, Index joints) {
  const YAML::Node node = root["samples"];
  const Index samples = node ? yaml::integer(c, node, "samples") : 1001;
  if (samples < 2) c.fail(node, "samples", fmt::format("must be at least 2, got {}", samples));
  if (samples > kMaxSamples) c.fail(node, "samples", fmt::format("must be at most {}, got {}", kMaxSamples, samples));
  require_memory(static_cast<double>(samples) * static_cast<double>(joints) * kNumbersPerSampleAndJoint * sizeof(double),
                 fmt::format("{}: {} samples x {} joints (the motion and its reactions, {} numbers each)", c.file,
                             samples, joints, kNumbersPerSampleAndJoint));
  return samples;
}

// The optional `joints` list: one mapping per joint of the robot, each checked against `keys`.
YAML::Node joint_list(const yaml::Context& c, const YAML::Node& root, Index joints,
                      const std::vector<std::string>& keys) {
  const YAML::Node list = root["joints"];
  if (!list) return list;
  if (!list.IsSequence() || static_cast<Index>(list.size()) != joints)
    c.fail(list, "joints", fmt::format("expected a list of {} entries (one per joint of the robot)", joints));
  for (Index j = 0; j < joints; ++j) yaml::check_keys(c, list[j], fmt::format("joints[{}]", j), keys);
  return list;
}

std::vector<double> numbers(const yaml::Context& c, const YAML::Node& node, const std::string& field) {
  if (!node.IsSequence()) c.fail(node, field, "expected a list of numbers");
  std::vector<double> values;
  for (std::size_t k = 0; k < node.size(); ++k)
    values.push_back(yaml::real(c, node[k], fmt::format("{}[{}]", field, k)));
  return values;
}

// Start, end and a positive time (cycloidal `period`, quintic `duration`) for every joint: the
// top-level values are defaults that the entries of `joints` override.
struct PointToPoint {
  double start, end, time;
};
std::vector<PointToPoint> read_point_to_point(const yaml::Context& c, const YAML::Node& root, Index joints,
                                              const char* time_key) {
  yaml::check_keys(c, root, "", {"type", "angle_unit", "samples", "start", "end", time_key, "joints"});
  const double scale = yaml::angle_scale(c, root);
  const auto read = [&](const YAML::Node& map, const std::string& parent, const char* key, double fallback) {
    const YAML::Node node = map[key];
    if (!node) return fallback;
    const double value = yaml::real(c, node, field_name(parent, key));
    if (std::string_view(key) == time_key && !(value > 0))
      c.fail(node, field_name(parent, key), fmt::format("must be positive, got {}", node.Scalar()));
    return value;
  };
  const PointToPoint common{read(root, "", "start", 0), read(root, "", "end", 180), read(root, "", time_key, 10)};
  std::vector<PointToPoint> result(joints, common);
  const YAML::Node list = joint_list(c, root, joints, {"start", "end", time_key});
  for (Index j = 0; j < joints; ++j) {
    if (list) {
      const std::string field = fmt::format("joints[{}]", j);
      result[j] = {read(list[j], field, "start", common.start), read(list[j], field, "end", common.end),
                   read(list[j], field, time_key, common.time)};
    }
    result[j].start *= scale;
    result[j].end *= scale;
  }
  return result;
}

// Times and positions of every joint: its own (in `joints`) or else the top-level ones.
std::vector<ViaJoint> read_via_joints(const yaml::Context& c, const YAML::Node& root, Index joints) {
  yaml::check_keys(c, root, "", {"type", "angle_unit", "samples", "times", "positions", "joints"});
  const double scale = yaml::angle_scale(c, root);
  const YAML::Node list = joint_list(c, root, joints, {"times", "positions"});
  std::vector<ViaJoint> result;
  for (Index j = 0; j < joints; ++j) {
    const std::string parent = list ? fmt::format("joints[{}]", j) : "";
    const auto pick = [&](const char* key) {
      if (list && list[j][key]) return std::pair{list[j][key], field_name(parent, key)};
      if (root[key]) return std::pair{root[key], std::string(key)};
      c.fail(list ? list[j] : root, field_name(parent, key), "missing required field");
    };
    const auto [times_node, times_field] = pick("times");
    const auto [positions_node, positions_field] = pick("positions");
    ViaJoint via{numbers(c, times_node, times_field), numbers(c, positions_node, positions_field)};
    if (via.times.size() < 2) c.fail(times_node, times_field, "expected at least 2 via times");
    if (via.times[0] < 0)
      c.fail(times_node[0], times_field + "[0]", fmt::format("must not be negative, got {}", via.times[0]));
    for (std::size_t k = 1; k < via.times.size(); ++k)
      if (!(via.times[k] > via.times[k - 1]))
        c.fail(times_node[k], fmt::format("{}[{}]", times_field, k),
               fmt::format("times must increase strictly ({} after {})", via.times[k], via.times[k - 1]));
    if (via.positions.size() != via.times.size())
      c.fail(positions_node, positions_field,
             fmt::format("expected {} positions (one per time of {}), got {}", via.times.size(), times_field,
                         via.positions.size()));
    for (double& position : via.positions) position *= scale;
    result.push_back(std::move(via));
  }
  return result;
}

// A CSV file of positions named by a YAML file, smoothed with the noise given there.
Trajectory load_referenced_csv(const yaml::Context& c, const YAML::Node& root, Index joints,
                               const std::vector<std::string>& names) {
  yaml::check_keys(c, root, "", {"type", "file", "smoothing"});
  const YAML::Node file = yaml::required(c, root, "", "file");
  std::filesystem::path csv = yaml::text(c, file, "file");
  if (csv.is_relative()) csv = std::filesystem::path(c.file).parent_path() / csv;
  if (csv.extension() != ".csv") c.fail(file, "file", fmt::format("expected a .csv file, got '{}'", file.Scalar()));
  if (!std::filesystem::exists(csv)) c.fail(file, "file", fmt::format("no such file '{}'", csv.string()));

  Vector noise = Vector::Zero(joints);
  const YAML::Node smoothing = root["smoothing"];
  if (smoothing) {
    const bool per_joint = smoothing.IsSequence();
    if (per_joint && static_cast<Index>(smoothing.size()) != joints)
      c.fail(smoothing, "smoothing",
             fmt::format("expected a number or a list of {} (one per joint of the robot)", joints));
    for (Index j = 0; j < joints; ++j) {
      const YAML::Node node = per_joint ? smoothing[j] : smoothing;
      const std::string field = per_joint ? fmt::format("smoothing[{}]", j) : "smoothing";
      noise[j] = yaml::real(c, node, field);
      if (noise[j] < 0)
        c.fail(node, field, fmt::format("must not be negative (0 interpolates), got {}", node.Scalar()));
    }
  }
  bool with_derivatives = false;
  Trajectory trajectory = read_csv_trajectory(csv.string(), joints, names, with_derivatives);
  if (with_derivatives) {
    if ((noise.array() > 0).any())
      c.fail(smoothing, "smoothing",
             fmt::format("{} gives velocities and accelerations: only positions can be smoothed", csv.string()));
  } else {
    const Matrix measured = trajectory.q;
    smooth_by_spline(trajectory.time, measured, noise, trajectory.q, trajectory.qd, trajectory.qdd);
  }
  return trajectory;
}

Trajectory load_trajectory_file(const std::string& path, Index joints, const std::vector<std::string>& names);

// Whether `path` is a YAML task set: checked before a task set loads it as one of its tasks, since
// a set that named itself (or one that names it) would otherwise recurse without end.
bool is_task_set_file(const std::string& path) {
  if (!path.ends_with(".yaml") && !path.ends_with(".yml")) return false;
  const YAML::Node root = load_yaml_file(path, "trajectory");
  return root.IsMap() && root["type"] && root["type"].IsScalar() && root["type"].Scalar() == "tasks";
}

// A task set: trajectory files (relative to this one), each with its share of the duty cycle.
Trajectory load_task_set(const yaml::Context& c, const YAML::Node& root, Index joints,
                         const std::vector<std::string>& names) {
  yaml::check_keys(c, root, "", {"type", "tasks"});
  const YAML::Node tasks = yaml::required(c, root, "", "tasks");
  if (!tasks.IsSequence() || tasks.size() == 0) c.fail(tasks, "tasks", "expected a non-empty list of tasks");
  std::vector<NamedTrajectory> parts;
  Index samples = 0;
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    const std::string field = fmt::format("tasks[{}]", k);
    const YAML::Node task = tasks[k];
    if (!task.IsMap()) c.fail(task, field, "expected a mapping with name, trajectory and weight");
    yaml::check_keys(c, task, field, {"name", "trajectory", "weight"});
    NamedTrajectory part;
    part.name = task["name"] ? yaml::text(c, task["name"], field + ".name") : field;
    for (const NamedTrajectory& other : parts)
      if (other.name == part.name) c.fail(task, field + ".name", fmt::format("task '{}' is named twice", part.name));
    part.weight = yaml::real_or(c, task, field, "weight", 1);
    if (!(part.weight > 0)) c.fail(task["weight"], field + ".weight", fmt::format("must be positive, got {}", part.weight));
    const YAML::Node file = yaml::required(c, task, field, "trajectory");
    std::filesystem::path path = yaml::text(c, file, field + ".trajectory");
    if (path.is_relative()) path = std::filesystem::path(c.file).parent_path() / path;
    if (is_task_set_file(path.string()))
      c.fail(file, field + ".trajectory", fmt::format("'{}' is itself a task set; task sets do not nest", path.string()));
    part.trajectory = load_trajectory_file(path.string(), joints, names);
    // The cap of one trajectory holds for the whole set, checked task by task so that a set of
    // many large tasks is refused before it is all in memory.
    samples += part.trajectory.sample_count();
    if (samples > kMaxSamples)
      c.fail(file, field + ".trajectory",
             fmt::format("the task set has {} samples with this task, more than the {} allowed in all", samples,
                         kMaxSamples));
    parts.push_back(std::move(part));
  }
  return combine_tasks(parts, c.file);
}

Trajectory load_yaml_trajectory(const std::string& path, Index joints, const std::vector<std::string>& names) {
  const yaml::Context c{path};
  const YAML::Node root = load_yaml_file(path, "trajectory");
  if (!root.IsMap()) c.fail(root, "(top level)", "expected a mapping");
  const YAML::Node type_node = yaml::required(c, root, "", "type");
  const std::string type = yaml::text(c, type_node, "type");
  Trajectory trajectory;
  if (type == "cycloidal") {
    std::vector<CycloidalJoint> cycloidal;
    for (const auto& joint : read_point_to_point(c, root, joints, "period"))
      cycloidal.push_back({joint.start, joint.end, joint.time});
    trajectory = cycloidal_trajectory(cycloidal, read_samples(c, root, joints));
  } else if (type == "quintic") {
    std::vector<QuinticJoint> quintic;
    for (const auto& joint : read_point_to_point(c, root, joints, "duration"))
      quintic.push_back({joint.start, joint.end, joint.time});
    trajectory = quintic_trajectory(quintic, read_samples(c, root, joints));
  } else if (type == "via") {
    trajectory = via_trajectory(read_via_joints(c, root, joints), read_samples(c, root, joints));
  } else if (type == "csv") {
    trajectory = load_referenced_csv(c, root, joints, names);
  } else if (type == "tasks") {
    trajectory = load_task_set(c, root, joints, names);
  } else {
    c.fail(type_node, "type", fmt::format("expected cycloidal, quintic, via, csv or tasks, got '{}'", type));
  }
  trajectory.source = path;
  return trajectory;
}

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Trajectory load_trajectory_file(const std::string& path, Index joints, const std::vector<std::string>& names) {
  if (ends_with(path, ".csv")) return load_csv_trajectory(path, joints, names);
  if (ends_with(path, ".yaml") || ends_with(path, ".yml")) return load_yaml_trajectory(path, joints, names);
  read_text_file(path, "trajectory");  // a missing file or a directory is named as such first
  throw InputError(fmt::format("{}: unknown trajectory format (expected .yaml, .yml or .csv)", path));
}

}  // namespace

Trajectory load_trajectory(const std::string& path, Index joints, const std::vector<std::string>& joint_names) {
  Trajectory trajectory = load_trajectory_file(path, joints, joint_names);
  // Finite inputs can still give an infinite motion (a period of 1e-300 s, vias 1e-300 s apart).
  const std::pair<const char*, const Matrix*> quantities[] = {
      {"position", &trajectory.q}, {"velocity", &trajectory.qd}, {"acceleration", &trajectory.qdd}};
  for (const auto& [name, values] : quantities)
    for (Index s = 0; s < values->rows(); ++s)
      for (Index j = 0; j < values->cols(); ++j)
        if (!std::isfinite((*values)(s, j)))
          throw InputError(fmt::format("{}: the {} of joint {} at t = {} s (sample {}) is not finite: the motion is too "
                                       "fast for doubles (a period, duration or time between vias too short?)",
                                       path, name, j + 1, trajectory.time[s], s + 1));
  return trajectory;
}

}  // namespace cfw
