#include "support.hpp"

#include <cfw/error.hpp>
#include <cfw/registry.hpp>

#include <doctest/doctest.h>

using namespace cfw;

namespace {
std::shared_ptr<Model> sevenpoint(const OptionAssignments& options = {}) {
  return PluginRegistry().create_model("sevenpoint", options);
}
}  // namespace

TEST_CASE("sevenpoint: the start point is equimomental to the original links (round trip to 1e-12)") {
  for (const Robot& robot : {default_robot(), test::random_robot(7, 21, true)}) {
    const auto model = sevenpoint();
    const Parametrisation p = model->parametrise(robot);
    REQUIRE(p.variable_count() == 7 * robot.joint_count());
    const Vector parameters = p.map * p.start + p.offset;
    const Robot back = robot.with_inertial_parameters(parameters);
    for (Index i = 0; i < robot.joint_count(); ++i) {
      INFO(robot.name << " link " << i + 1);
      CHECK(back.links[i].mass == doctest::Approx(robot.links[i].mass).epsilon(1e-12));
      CHECK((back.links[i].com - robot.links[i].com).norm() < 1e-12);
      CHECK((back.links[i].inertia_com - robot.links[i].inertia_com).norm() < 1e-12 * robot.links[i].inertia_com.norm());
      // The point masses themselves reproduce the same sums.
      double mass = 0;
      Vector3 moment = Vector3::Zero();
      for (const PointMass& point : model->point_masses(p.start, i)) {
        mass += point.mass;
        moment += point.mass * point.position;
      }
      CHECK(mass == doctest::Approx(robot.links[i].mass).epsilon(1e-12));
      CHECK((moment / mass - robot.links[i].com).norm() < 1e-12);
    }
  }
}

TEST_CASE("sevenpoint: PUMA link 1 has the signed masses of docs/conventions.md") {
  const Parametrisation p = sevenpoint()->parametrise(default_robot());
  const std::array<double, 7> expected{2.630, 0, 3.021, -0.391, 2.630, -0.391, 3.021};
  for (Index j = 0; j < 7; ++j) CHECK(p.start[j] == doctest::Approx(expected[j]).epsilon(1e-3).scale(1));
}

TEST_CASE("sevenpoint: bounds and linear constraints of eq. (29b)") {
  const Robot robot = default_robot();
  const Parametrisation signed_masses = sevenpoint()->parametrise(robot);
  CHECK(std::isinf(signed_masses.lower[0]));
  REQUIRE(signed_masses.linear.count() == 6);
  CHECK(signed_masses.linear.lower[1] == robot.links[1].mass);
  CHECK(signed_masses.linear.upper[1] == 5 * robot.links[1].mass);
  CHECK((signed_masses.linear.matrix.row(1).segment(7, 7).array() == 1).all());
  CHECK(signed_masses.linear.matrix.row(1).sum() == 7);
  const Parametrisation nonnegative = sevenpoint({{"nonnegative", "true"}, {"mass_max_factor", "2"}})->parametrise(robot);
  CHECK((nonnegative.lower.array() == 0).all());
  CHECK(nonnegative.linear.upper[0] == 2 * robot.links[0].mass);
  CHECK_THROWS_WITH_AS(sevenpoint({{"mass_min_factor", "0"}}),
                       doctest::Contains("option mass_min_factor=0 is invalid: out of range: expected a value in (0, 1e+06]"),
                       OptionError);
}

TEST_CASE("sevenpoint: a link that violates condition (14) about O_{i+1} is named") {
  Robot robot = default_robot();
  // A thin disc in x-y far along z: Izz about O_{i+1} exceeds Ixx + Iyy... make it violate (14).
  robot.links[2].com = Vector3::Zero();
  robot.links[2].inertia_com = Vector3(0.1, 0.1, 0.2).asDiagonal();  // Ixx + Iyy - Izz = 0
  CHECK_THROWS_WITH_AS(sevenpoint()->parametrise(robot),
                       doctest::Contains("model sevenpoint: link 'link3' violates condition (14)"), InputError);
}
