#include "reduction.hpp"  // the kernel's private reduction (cfw::internal)
#include "support.hpp"

#include <cfw/error.hpp>
#include <cfw/problem.hpp>
#include <cfw/reactions.hpp>
#include <cfw/registry.hpp>

#include <doctest/doctest.h>

using namespace cfw;

namespace {

struct Setup {
  Robot robot;
  Trajectory trajectory;
  std::shared_ptr<Model> model;
  std::shared_ptr<Objective> objective;
  std::unique_ptr<Regressor> regressor;
  Parametrisation parametrisation;
};

Setup make(const Robot& robot, const OptionAssignments& objective_options, Index samples = 201) {
  Setup s;
  s.robot = robot;
  std::vector<CycloidalJoint> joints;
  for (Index j = 0; j < robot.joint_count(); ++j) joints.push_back({0.1 * j, 1.0 + 0.3 * j, 4.0});
  s.trajectory = cycloidal_trajectory(joints, samples);
  const PluginRegistry registry;
  s.model = registry.create_model("sevenpoint", {});
  s.objective = registry.create_objective("rms", objective_options);
  s.regressor = std::make_unique<Regressor>(robot, s.trajectory);
  s.parametrisation = s.model->parametrise(robot);
  s.objective = test::composed(s.objective, *s.regressor, s.parametrisation);
  return s;
}

Vector random_point(const Vector& around, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  return around + Vector::NullaryExpr(around.size(), [&] { return u(rng); });
}

}  // namespace

TEST_CASE("rms: gradient and Hessian agree with central finite differences") {
  for (const char* mode : {"full", "constraint"}) {
    for (const Robot& robot : {default_robot(), test::random_robot(4, 9, true)}) {
      Setup s = make(robot, {{"moment", mode}, {"force_weight", "0.3"}, {"moment_weight", "0.7"}});
      const Vector x = random_point(s.parametrisation.start, 4);
      const Vector g = s.objective->gradient(x);
      const Matrix h = s.objective->hessian(x);
      const double step = 1e-5;
      Vector fd_g(x.size());
      Matrix fd_h(x.size(), x.size());
      for (Index k = 0; k < x.size(); ++k) {
        Vector plus = x, minus = x;
        plus[k] += step;
        minus[k] -= step;
        fd_g[k] = (s.objective->value(plus) - s.objective->value(minus)) / (2 * step);
        fd_h.col(k) = (s.objective->gradient(plus) - s.objective->gradient(minus)) / (2 * step);
      }
      INFO("moment=" << mode << " robot " << robot.name);
      CHECK(test::relative_difference(g, fd_g) < 1e-7);
      CHECK(test::relative_difference(h, fd_h) < 1e-6);
      CHECK(test::relative_difference(h, h.transpose()) < 1e-14);
    }
  }
}

TEST_CASE("rms: the value at any design equals RMS reactions by direct Newton-Euler") {
  const Robot robot = test::random_robot(5, 31, true);
  for (const char* mode : {"full", "constraint"}) {
    Setup s = make(robot, {{"moment", mode}, {"force_weight", "1,2,3,4,5"}, {"moment_weight", "0.5"}});
    const Vector x = random_point(s.parametrisation.start, 8);
    const Robot design = robot.with_inertial_parameters(s.parametrisation.map * x + s.parametrisation.offset);
    const RmsTable rms = rms_table(reaction_history(design, s.trajectory));
    const bool full = std::string(mode) == "full";
    double expected = 0;
    for (Index j = 0; j < 5; ++j)
      expected += (j + 1) * (full ? rms.force[j] : rms.force_constraint[j]) +
                  0.5 * (full ? rms.moment[j] : rms.moment_constraint[j]);
    CHECK(s.objective->value(x) == doctest::Approx(expected).epsilon(1e-10));
  }
}

TEST_CASE("rms: the start point gives the original robot's z") {
  Setup s = make(default_robot(), {}, 1001);
  s.trajectory = default_trajectory(6);
  s.regressor = std::make_unique<Regressor>(s.robot, s.trajectory);
  s.objective = test::composed(PluginRegistry().create_objective("rms", {}), *s.regressor, s.parametrisation);
  const RmsTable rms = rms_table(reaction_history(s.robot, s.trajectory));
  CHECK(s.objective->value(s.parametrisation.start) == doctest::Approx(0.5 * (rms.force.sum() + rms.moment.sum())).epsilon(1e-12));
}

TEST_CASE("rms: weight lists must fit the robot") {
  const PluginRegistry registry;
  const Robot robot = default_robot();
  const auto objective = registry.create_objective("rms", {{"force_weight", "1,2"}});
  const Regressor regressor(robot, default_trajectory(6));
  const Parametrisation p = registry.create_model("sevenpoint", {})->parametrise(robot);
  CHECK_THROWS_WITH_AS(objective->prepare(ReactionModel(regressor)),
                       "objective rms: option force_weight=1,2 is invalid: expected one value or one per joint (6), got 2", OptionError);
  CHECK_THROWS_WITH_AS(registry.create_objective("rms", {{"moment_weight", "-1"}}),
                       "objective rms: option moment_weight=-1 is invalid: out of range: expected a value in [0, 1e+06]",
                       OptionError);
}

TEST_CASE("reactions: insensitive directions change no reaction, and pinning them keeps the objective") {
  const Robot robot = default_robot();
  Setup s = make(robot, {});
  const ReactionModel reactions(*s.regressor);
  const Matrix flat = insensitive_directions(reactions, s.parametrisation);
  REQUIRE(flat.cols() >= 1);  // e.g. link 1's Ixy: joint 1 turns about z_1 only
  const Vector x = random_point(s.parametrisation.start, 2);
  const Vector moved = x + 3.0 * flat.col(0);
  CHECK(s.objective->value(moved) == doctest::Approx(s.objective->value(x)).epsilon(1e-9));
  const auto reduction = pin_insensitive_directions(s.parametrisation, reactions);
  REQUIRE(reduction.has_value());
  CHECK(reduction->basis.cols() == s.parametrisation.variable_count() - flat.cols());
  CHECK((reduction->basis.transpose() * flat).norm() < 1e-12);
  // With finite bounds the directions are not free: no pinning.
  Parametrisation bounded = s.parametrisation;
  bounded.lower.setZero();
  CHECK_FALSE(pin_insensitive_directions(bounded, reactions).has_value());
}

TEST_CASE("problem: parametrisations with impossible bounds are refused by name") {
  Parametrisation p = PluginRegistry().create_model("sevenpoint", {})->parametrise(default_robot());
  CHECK_NOTHROW(validate(p));
  Parametrisation swapped = p;
  std::swap(swapped.linear.lower[2], swapped.linear.upper[2]);
  CHECK_THROWS_WITH_AS(validate(swapped),
                       "linear constraint 2 (link3 total mass (eq. 23b)): lower bound 43.835 is greater than upper "
                       "bound 8.767",
                       InputError);
  Parametrisation infinite = p;
  infinite.lower[0] = std::numeric_limits<double>::infinity();
  infinite.upper[0] = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH_AS(validate(infinite), "variable 0 (link1.m1): bounds [inf, inf] admit no value", InputError);
  Parametrisation nan = p;
  nan.linear.upper[1] = std::nan("");
  CHECK_THROWS_AS(validate(nan), InputError);
}
