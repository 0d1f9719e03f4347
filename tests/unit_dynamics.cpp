#include "support.hpp"

#include <cfw/dynamics.hpp>

#include <doctest/doctest.h>

#include <numbers>
#include <optional>

using namespace cfw;

namespace {

void check_regressor_matches_newton_euler(const Robot& robot, const Robot& other_masses) {
  const Trajectory states = test::random_states(robot.joint_count(), 50, 7);
  const Regressor regressor(robot, states);
  for (const Robot* r : {&robot, &other_masses}) {
    const Vector parameters = r->inertial_parameters();
    for (Index s = 0; s < states.sample_count(); ++s) {
      const auto direct = reaction_wrenches(*r, states.q.row(s).transpose(), states.qd.row(s).transpose(),
                                            states.qdd.row(s).transpose());
      for (Index j = 0; j < robot.joint_count(); ++j) {
        const Wrench w = regressor.wrench(j, s, parameters);
        INFO("sample " << s << " joint " << j);
        CHECK(test::relative_difference(w, direct[j]) < 1e-9);
      }
    }
  }
}

}  // namespace

TEST_CASE("dynamics: the PUMA's original RMS reactions match the paper's Table 2 within 1 %") {
  const RmsTable rms = rms_table(reaction_history(default_robot(), default_trajectory(6)));
  for (Index j = 0; j < 6; ++j) {
    INFO("joint " << j + 1);
    CHECK(rms.force[j] == doctest::Approx(test::kPaperForce[j]).epsilon(0.01));
    CHECK(rms.moment[j] == doctest::Approx(test::kPaperMoment[j]).epsilon(0.01));
  }
  // The independently computed values of docs/conventions.md pin the conventions much tighter than 1 %.
  const std::array<double, 6> force{367.975, 264.790, 110.220, 24.138, 13.798, 3.452};
  const std::array<double, 6> moment{73.073, 75.567, 14.522, 5.440, 0.1116, 0.0758};
  for (Index j = 0; j < 6; ++j) {
    CHECK(rms.force[j] == doctest::Approx(force[j]).epsilon(2e-4));
    CHECK(rms.moment[j] == doctest::Approx(moment[j]).epsilon(5e-4));
  }
}

TEST_CASE("dynamics: the regressor equals direct Newton-Euler on random states") {
  SUBCASE("PUMA 560") {
    Robot heavier = default_robot();
    for (auto& link : heavier.links) {
      link.mass *= 1.7;
      link.com += Vector3(0.01, -0.02, 0.03);
    }
    check_regressor_matches_newton_euler(default_robot(), heavier);
  }
  SUBCASE("random 7-link arm with prismatic joints") {
    const Robot robot = test::random_robot(7, 11, true);
    Robot other = test::random_robot(7, 12, true);
    for (Index i = 0; i < 7; ++i) {  // same kinematics, other mass properties
      Link kinematic = robot.links[i];
      kinematic.mass = other.links[i].mass;
      kinematic.com = other.links[i].com;
      kinematic.inertia_com = other.links[i].inertia_com;
      other.links[i] = kinematic;
    }
    check_regressor_matches_newton_euler(robot, other);
  }
}

TEST_CASE("dynamics: static reactions are the supported weights") {
  const Robot robot = default_robot();
  const Vector zero = Vector::Zero(6);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int trial = 0; trial < 5; ++trial) {
    const Vector q = Vector::NullaryExpr(6, [&] { return u(rng); });
    const auto wrenches = reaction_wrenches(robot, q, zero, zero);
    double supported = 0;
    for (Index j = 5; j >= 0; --j) {
      supported += robot.links[j].mass;
      CHECK(wrenches[j].head<3>().norm() == doctest::Approx(supported * 9.81).epsilon(1e-12));
    }
  }
}

TEST_CASE("dynamics: a planar 2R arm matches its closed-form equations of motion") {
  // Links along x_{i+1}, joints about vertical... gravity along -y of the base, in the arm's plane.
  const double a1 = 0.7, a2 = 0.5, m1 = 3.0, m2 = 2.0, lc1 = 0.3, lc2 = 0.2, I1 = 0.11, I2 = 0.07, g = 9.81;
  Robot robot;
  robot.gravity = Vector3(0, -g, 0);
  for (const auto& [a, m, lc, I] : {std::tuple{a1, m1, lc1, I1}, std::tuple{a2, m2, lc2, I2}}) {
    Link link;
    set_dh_parameters(link, DhParameters{DhConvention::standard, a, 0, 0, 0});
    link.mass = m;
    link.com = Vector3(lc - a, 0, 0);  // from O_{i+1}, which sits at the link's far end
    link.inertia_com = Vector3(I, I, I).asDiagonal();
    robot.links.push_back(link);
  }
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int trial = 0; trial < 20; ++trial) {
    const double q1 = u(rng), q2 = u(rng), w1 = u(rng), w2 = u(rng), al1 = u(rng), al2 = u(rng);
    const auto wrench = reaction_wrenches(robot, Eigen::Vector2d(q1, q2), Eigen::Vector2d(w1, w2), Eigen::Vector2d(al1, al2));
    const double c2 = std::cos(q2), s2 = std::sin(q2), c1 = std::cos(q1), c12 = std::cos(q1 + q2);
    const double M11 = m1 * lc1 * lc1 + I1 + m2 * (a1 * a1 + lc2 * lc2 + 2 * a1 * lc2 * c2) + I2;
    const double M12 = m2 * (lc2 * lc2 + a1 * lc2 * c2) + I2, M22 = m2 * lc2 * lc2 + I2;
    const double h = m2 * a1 * lc2 * s2;
    const double tau1 = M11 * al1 + M12 * al2 - h * (2 * w1 * w2 + w2 * w2) + g * ((m1 * lc1 + m2 * a1) * c1 + m2 * lc2 * c12);
    const double tau2 = M12 * al1 + M22 * al2 + h * w1 * w1 + g * m2 * lc2 * c12;
    CHECK(drive_effort(JointType::revolute, wrench[0]) == doctest::Approx(tau1).epsilon(1e-12));
    CHECK(drive_effort(JointType::revolute, wrench[1]) == doctest::Approx(tau2).epsilon(1e-12));
    // Force on link 2 = m2 (acceleration of its mass centre - g), by hand.
    const double q12 = q1 + q2, w12 = w1 + w2, al12 = al1 + al2;
    const Eigen::Vector2d acc1 = a1 * (al1 * Eigen::Vector2d(-std::sin(q1), c1) - w1 * w1 * Eigen::Vector2d(c1, std::sin(q1)));
    const Eigen::Vector2d acc2 =
        acc1 + lc2 * (al12 * Eigen::Vector2d(-std::sin(q12), c12) - w12 * w12 * Eigen::Vector2d(c12, std::sin(q12)));
    const double force2 = (m2 * (acc2 - Eigen::Vector2d(0, -g))).norm();
    CHECK(wrench[1].head<3>().norm() == doctest::Approx(force2).epsilon(1e-12));
    CHECK(wrench[1][force_z] == doctest::Approx(0).epsilon(1e-12));
  }
}

TEST_CASE("dynamics: wrench rows for full and constraint magnitudes") {
  using V = std::vector<Index>;
  CHECK(wrench_rows(JointType::revolute, Quantity::moment, MomentMode::full) == V{moment_x, moment_y, moment_z});
  CHECK(wrench_rows(JointType::revolute, Quantity::moment, MomentMode::constraint) == V{moment_x, moment_y});
  CHECK(wrench_rows(JointType::revolute, Quantity::force, MomentMode::constraint) == V{force_x, force_y, force_z});
  CHECK(wrench_rows(JointType::prismatic, Quantity::force, MomentMode::constraint) == V{force_x, force_y});
  // The paper's n5, n6 need the full moment; the constraint part alone gives 0.096, 0.075.
  const RmsTable rms = rms_table(reaction_history(default_robot(), default_trajectory(6)));
  CHECK(rms.moment_constraint[4] == doctest::Approx(0.096).epsilon(0.01));
  CHECK(rms.moment_constraint[5] == doctest::Approx(0.075).epsilon(0.01));
}

TEST_CASE("reactions: a ReactionModel made from a robot and a trajectory keeps its own regressor") {
  const Trajectory trajectory = test::random_states(6, 40, 3);
  const Regressor regressor(default_robot(), trajectory);
  const ReactionModel borrowed(regressor);
  std::optional<ReactionModel> owned;
  {
    const Robot robot = default_robot();
    const Trajectory copy = trajectory;
    owned.emplace(robot, copy);  // both gone below: the model holds what it needs
  }
  const ReactionModel copy = *owned;  // copies share the state
  owned.reset();
  CHECK(copy.joint_count() == 6);
  CHECK(copy.sample_count() == 40);
  CHECK(copy.variable_count() == 60);
  CHECK(copy.joint_type(1) == JointType::revolute);
  CHECK(copy.robot().joint_count() == 6);
  CHECK(copy.trajectory().q == trajectory.q);
  const std::vector<Index> rows{force_x, moment_z};
  CHECK(copy.mean_square_gram(2, rows) == borrowed.mean_square_gram(2, rows));
  CHECK(copy.affine_rows(4, rows) == borrowed.affine_rows(4, rows));
}
