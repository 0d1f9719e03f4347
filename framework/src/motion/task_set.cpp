// Task sets: several trajectories, each a share of the arm's duty cycle, as one sample set.
#include <cfw/error.hpp>
#include <cfw/trajectory.hpp>

#include <fmt/format.h>

#include <cmath>

namespace cfw {

Vector Trajectory::sample_weights() const {
  const Index N = sample_count();
  if (tasks.empty()) return Vector::Constant(N, 1.0 / static_cast<double>(N));
  double total = 0;
  Index next = 0;
  for (const Task& task : tasks) {
    if (task.first != next || task.count < 1 || !(task.weight > 0) || !std::isfinite(task.weight))
      throw Error(fmt::format("trajectory {}: task '{}' does not describe the next samples with a positive weight", source,
                              task.name));
    next += task.count;
    total += task.weight;
  }
  if (next != N) throw Error(fmt::format("trajectory {}: its tasks cover {} of {} samples", source, next, N));
  Vector weights(N);
  for (const Task& task : tasks)
    weights.segment(task.first, task.count).setConstant(task.weight / total / static_cast<double>(task.count));
  return weights;
}

Trajectory combine_tasks(const std::vector<NamedTrajectory>& parts, const std::string& source) {
  if (parts.empty()) throw InputError(fmt::format("{}: a task set needs at least one task", source));
  Trajectory all;
  all.source = source;
  Index samples = 0;
  const Index joints = parts.front().trajectory.joint_count();
  for (const NamedTrajectory& part : parts) {
    if (part.trajectory.joint_count() != joints)
      throw InputError(fmt::format("{}: task '{}' has {} joints, task '{}' has {}", source, part.name,
                                   part.trajectory.joint_count(), parts.front().name, joints));
    if (!part.trajectory.tasks.empty())
      throw InputError(fmt::format("{}: task '{}' is itself a task set; task sets do not nest", source, part.name));
    if (!(part.weight > 0) || !std::isfinite(part.weight))
      throw InputError(fmt::format("{}: task '{}' needs a positive weight, got {}", source, part.name, part.weight));
    all.tasks.push_back({part.name, samples, part.trajectory.sample_count(), part.weight});
    samples += part.trajectory.sample_count();
  }
  all.time.resize(samples);
  for (Matrix* m : {&all.q, &all.qd, &all.qdd}) m->resize(samples, joints);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const Trajectory& t = parts[k].trajectory;
    const Index first = all.tasks[k].first, count = t.sample_count();
    all.time.segment(first, count) = t.time;
    all.q.middleRows(first, count) = t.q;
    all.qd.middleRows(first, count) = t.qd;
    all.qdd.middleRows(first, count) = t.qdd;
  }
  return all;
}

}  // namespace cfw
