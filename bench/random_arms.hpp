// Random serial arms and random joint states: the workloads of cfw_bench's links sweep and the
// inputs of the tests' cross-checks (tests/support.hpp includes this). They live with the bench so
// that the bench program needs nothing from tests/; namespace cfw::test as the tests' helpers.
#pragma once

#include <cfw/robot.hpp>
#include <cfw/trajectory.hpp>

#include <Eigen/Geometry>

#include <random>
#include <string>

namespace cfw::test {

// A random serial arm with `n` links, some prismatic, random DH of both conventions (alternating)
// and random physical inertias.
inline Robot random_robot(Index n, unsigned seed, bool with_prismatic) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Robot robot;
  robot.name = "random";
  robot.source = "<random>";
  robot.gravity = Vector3(0.3, -0.2, -9.81);
  for (Index i = 0; i < n; ++i) {
    Link link;
    link.name = "link" + std::to_string(i + 1);
    link.joint = with_prismatic && i % 3 == 1 ? JointType::prismatic : JointType::revolute;
    DhParameters dh;
    dh.convention = i % 2 == 0 ? DhConvention::standard : DhConvention::modified;
    dh.a = 0.5 * u(rng);
    dh.b = 0.3 * u(rng);
    dh.alpha = 3 * u(rng);
    dh.theta = u(rng);
    set_dh_parameters(link, dh);
    link.mass = 1 + 4 * (u(rng) + 1);
    link.com = 0.2 * Vector3(u(rng), u(rng), u(rng));
    // A physical inertia: principal moments from a box, rotated at random.
    const Vector3 sides(0.1 + 0.3 * (u(rng) + 1), 0.1 + 0.3 * (u(rng) + 1), 0.1 + 0.3 * (u(rng) + 1));
    const Vector3 moments = link.mass / 12 *
                            Vector3(sides.y() * sides.y() + sides.z() * sides.z(), sides.x() * sides.x() + sides.z() * sides.z(),
                                    sides.x() * sides.x() + sides.y() * sides.y());
    const Matrix3 rotation = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    link.inertia_com = rotation * moments.asDiagonal() * rotation.transpose();
    robot.links.push_back(link);
  }
  return robot;
}

// Random joint states, one per sample (times only need to increase).
inline Trajectory random_states(Index joints, Index samples, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Trajectory t;
  t.time = Vector::LinSpaced(samples, 0, 1);
  t.q = Matrix::NullaryExpr(samples, joints, [&] { return 3 * u(rng); });
  t.qd = Matrix::NullaryExpr(samples, joints, [&] { return 2 * u(rng); });
  t.qdd = Matrix::NullaryExpr(samples, joints, [&] { return 5 * u(rng); });
  return t;
}

}  // namespace cfw::test
