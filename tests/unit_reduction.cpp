// The reduction (reduction.hpp, private to the kernel): pin_insensitive_directions and reduce, checked against
// direct Newton-Euler (reaction_wrenches) rather than the regressor they are built on, on a link
// whose insensitive parameters are known in closed form and on random arms.
#include "support.hpp"

#include "reduction.hpp"  // the kernel's private reduction (cfw::internal)

#include <cfw/reactions.hpp>

#include <doctest/doctest.h>

#include <limits>

using namespace cfw;

namespace {

const double kInfinity = std::numeric_limits<double>::infinity();

// One revolute link on a vertical axis (gravity along it), its frame on the axis (DH all zero).
// In the link frame the reaction at the joint is f = m a_O + qdd z x h + qd^2 z x (z x h) and
// n = I_O (qdd z) + qd^2 z x (I_O z) + h x a_O with a_O = -g along z: it involves m, h_x, h_y, I_zz,
// I_xz, I_yz only. h_z, I_xx, I_yy and I_xy change no reaction: four insensitive directions.
Robot vertical_link() {
  Robot robot;
  robot.name = "vertical link";
  robot.gravity = Vector3(0, 0, -9.81);
  Link link;
  link.name = "link1";
  set_dh_parameters(link, DhParameters{});
  link.mass = 3;
  link.com = Vector3(0.1, -0.05, 0.2);
  const Matrix3 rotation = Eigen::AngleAxisd(0.7, Vector3(1, 2, 3).normalized()).toRotationMatrix();
  link.inertia_com = rotation * Vector3(0.05, 0.08, 0.11).asDiagonal() * rotation.transpose();
  robot.links.push_back(link);
  return robot;
}

// phi = map x with unbounded variables, starting at the robot's parameters (map = identity, or
// [I 2I] for twice as many variables as phi).
Parametrisation free_parameters(const Robot& robot, bool duplicated) {
  const Index np = robot.joint_count() * kLinkParameters;
  Parametrisation p;
  Matrix map = Matrix::Identity(np, np);
  if (duplicated) {
    map.resize(np, 2 * np);
    map << Matrix::Identity(np, np), 2 * Matrix::Identity(np, np);
  }
  p.map = map.sparseView();
  p.offset = Vector::Zero(np);
  p.lower = Vector::Constant(map.cols(), -kInfinity);
  p.upper = Vector::Constant(map.cols(), kInfinity);
  p.start = duplicated ? Vector(robot.inertial_parameters() / 3).replicate(2, 1) : robot.inertial_parameters();
  return p;
}

// Every joint's reaction wrench at every sample, by direct Newton-Euler, each sample's weighted
// by sqrt(w_t): the squared norm of a difference is the mean square change over the duty cycle.
Vector weighted_reactions(const Robot& robot, const Trajectory& trajectory) {
  const Index n = robot.joint_count(), samples = trajectory.sample_count();
  const Vector weights = trajectory.sample_weights();
  Vector all(samples * n * kWrenchRows);
  for (Index t = 0; t < samples; ++t) {
    const std::vector<Wrench> wrenches = reaction_wrenches(robot, trajectory.q.row(t).transpose(),
                                                           trajectory.qd.row(t).transpose(), trajectory.qdd.row(t).transpose());
    for (Index j = 0; j < n; ++j)
      all.segment((t * n + j) * kWrenchRows, kWrenchRows) = std::sqrt(weights[t]) * wrenches[static_cast<std::size_t>(j)];
  }
  return all;
}

// The weighted reactions' change per unit step along the model direction `d` (exact: they are
// linear in phi; the step keeps the design near the start).
Vector reaction_change(const Robot& robot, const Trajectory& trajectory, const Parametrisation& p, const Vector& d) {
  const Vector phi = p.map * p.start + p.offset;
  const double step = 1e-2 / std::max((p.map * d).cwiseAbs().maxCoeff(), 1e-300);
  return (weighted_reactions(robot.with_inertial_parameters(phi + step * (p.map * d)), trajectory) -
          weighted_reactions(robot.with_inertial_parameters(phi), trajectory)) /
         step;
}

// The reduction spans exactly the sensitive directions: a unit step along each reduced variable
// changes the mean-square reactions by 1 and two of them are orthogonal in that measure (the
// scaling of pin_insensitive_directions), while every model direction outside the span (its
// orthogonal complement) changes no reaction. Returns the number of reduced variables.
Index check_spans_sensitive_directions(const Robot& robot, const Trajectory& trajectory, const Parametrisation& p) {
  const Regressor regressor(robot, trajectory);
  const ReactionModel reactions(regressor);
  const std::optional<Reduction> reduction = pin_insensitive_directions(p, reactions);
  REQUIRE(reduction.has_value());
  const Matrix& basis = reduction->basis;
  const Index nx = p.variable_count(), k = basis.cols();
  REQUIRE(basis.rows() == nx);
  REQUIRE(k > 0);
  REQUIRE(k < nx);
  CHECK(reduction->origin == p.start);
  // Orthogonal columns: normalised, they are an orthonormal basis.
  const Matrix unit = basis * basis.colwise().norm().cwiseInverse().asDiagonal();
  CHECK((unit.transpose() * unit - Matrix::Identity(k, k)).norm() < 1e-12);

  Matrix changes(weighted_reactions(robot, trajectory).size(), k);
  for (Index c = 0; c < k; ++c) changes.col(c) = reaction_change(robot, trajectory, p, basis.col(c));
  CHECK((changes.transpose() * changes - Matrix::Identity(k, k)).norm() < 1e-8);

  const Matrix complement = Eigen::HouseholderQR<Matrix>(basis).householderQ() * Matrix::Identity(nx, nx);
  for (Index c = k; c < nx; ++c) {
    INFO("dropped direction " << c - k);
    CHECK(reaction_change(robot, trajectory, p, complement.col(c)).norm() < 1e-9);
  }
  return k;
}

}  // namespace

TEST_CASE("reduction: a link on a vertical axis keeps exactly its six sensitive parameters") {
  const Robot robot = vertical_link();
  const Trajectory trajectory = test::random_states(1, 40, 3);
  const Parametrisation p = free_parameters(robot, false);
  CHECK(check_spans_sensitive_directions(robot, trajectory, p) == 6);
  const Regressor regressor(robot, trajectory);
  const Matrix basis = pin_insensitive_directions(p, ReactionModel(regressor))->basis;
  for (const Index dropped : {inertial::mcz, inertial::xx, inertial::yy, inertial::xy}) {
    INFO("parameter " << dropped);
    CHECK(basis.row(dropped).norm() < 1e-12 * basis.norm());
  }
  for (const Index kept : {inertial::mass, inertial::mcx, inertial::mcy, inertial::zz, inertial::yz, inertial::xz}) {
    INFO("parameter " << kept);
    CHECK(basis.row(kept).norm() > 1e-3 * basis.norm());
  }
}

TEST_CASE("reduction: random arms, with as many variables as phi and with twice as many") {
  for (const unsigned seed : {5u, 17u}) {
    const Robot robot = test::random_robot(3, seed, true);
    const Trajectory trajectory = test::random_states(3, 60, seed);
    INFO("seed " << seed);
    const Index k = check_spans_sensitive_directions(robot, trajectory, free_parameters(robot, false));
    // More variables than phi: the sensitive span is found from the small eigenproblem over phi
    // (sensitivity() in reactions.cpp), and has the same dimension.
    CHECK(check_spans_sensitive_directions(robot, trajectory, free_parameters(robot, true)) == k);
  }
}

TEST_CASE("reduction: reduce() maps the map, bounds, linear rows and start consistently") {
  const Robot robot = vertical_link();
  const Trajectory trajectory = test::random_states(1, 40, 3);
  const Regressor regressor(robot, trajectory);
  Parametrisation p = free_parameters(robot, true);
  // Rows over phi = x_1 + 2 x_2 (the mass; the mass and first moment along x): they see only
  // sensitive directions. One of them is one-sided.
  const Index mass = inertial::mass, mcx = inertial::mcx, second = kLinkParameters;
  p.linear.matrix = Matrix::Zero(2, p.variable_count());
  p.linear.matrix(0, mass) = 1;
  p.linear.matrix(0, second + mass) = 2;
  p.linear.matrix.row(1) = p.linear.matrix.row(0);
  p.linear.matrix(1, mcx) = 1;
  p.linear.matrix(1, second + mcx) = 2;
  p.linear.lower = (Vector(2) << 2, -kInfinity).finished();
  p.linear.upper = (Vector(2) << 15, 12).finished();
  p.linear.names = {"mass", "mass and first moment x"};
  const std::optional<Reduction> reduction = pin_insensitive_directions(p, ReactionModel(regressor));
  REQUIRE(reduction.has_value());
  const Parametrisation reduced = reduce(p, *reduction);
  const Index nz = reduction->basis.cols();
  REQUIRE(reduced.variable_count() == nz);
  CHECK(nz == 6);
  CHECK(reduced.start == Vector::Zero(nz));
  CHECK(reduction->expand(reduced.start) == p.start);
  CHECK(reduced.lower == Vector::Constant(nz, -kInfinity));
  CHECK(reduced.upper == Vector::Constant(nz, kInfinity));
  CHECK(reduced.variable_names.size() == static_cast<std::size_t>(nz));
  REQUIRE(reduced.linear.count() == 2);
  CHECK(reduced.linear.names == p.linear.names);
  CHECK(std::isinf(reduced.linear.lower[1]));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 3; ++trial) {
    const Vector z = Vector::NullaryExpr(nz, [&] { return u(rng); });
    const Vector x = reduction->expand(z);
    CHECK(test::relative_difference(reduced.map * z + reduced.offset, p.map * x + p.offset) < 1e-13);
    // Each row's distance from its limits is the same in both variables.
    const Vector row = reduced.linear.matrix * z, model_row = p.linear.matrix * x;
    CHECK(row[0] - reduced.linear.lower[0] == doctest::Approx(model_row[0] - p.linear.lower[0]).epsilon(1e-13));
    for (Index r = 0; r < 2; ++r)
      CHECK(row[r] - reduced.linear.upper[r] == doctest::Approx(model_row[r] - p.linear.upper[r]).epsilon(1e-13));
  }
}

TEST_CASE("reduction: none when the directions are not free, are seen by a constraint, or do not exist") {
  const Robot robot = vertical_link();
  const Trajectory trajectory = test::random_states(1, 40, 3);
  const Regressor regressor(robot, trajectory);
  const ReactionModel reactions(regressor);
  const Parametrisation free = free_parameters(robot, false);
  REQUIRE(pin_insensitive_directions(free, reactions).has_value());

  Parametrisation bounded = free;  // a finite bound on one variable, even a sensitive one
  bounded.lower[inertial::mass] = 0;
  CHECK_FALSE(pin_insensitive_directions(bounded, reactions).has_value());
  bounded = free;
  bounded.upper[inertial::xx] = 1;
  CHECK_FALSE(pin_insensitive_directions(bounded, reactions).has_value());

  Parametrisation seen = free;  // a linear row that moves along an insensitive direction
  seen.linear.matrix = Matrix::Zero(1, free.variable_count());
  seen.linear.matrix(0, inertial::mass) = 1;
  seen.linear.lower = Vector::Constant(1, 1);
  seen.linear.upper = Vector::Constant(1, 10);
  seen.linear.names = {"mass"};
  REQUIRE(pin_insensitive_directions(seen, reactions).has_value());  // the mass alone is sensitive
  seen.linear.matrix(0, inertial::xx) = 1e-3;
  CHECK_FALSE(pin_insensitive_directions(seen, reactions).has_value());

  // Variables that are the six sensitive parameters alone: nothing to pin.
  Parametrisation sensitive = free;
  Matrix select = Matrix::Zero(kLinkParameters, 6);
  Index c = 0;
  for (const Index kept : {inertial::mass, inertial::mcx, inertial::mcy, inertial::zz, inertial::yz, inertial::xz})
    select(kept, c++) = 1;
  sensitive.map = select.sparseView();
  sensitive.offset = robot.inertial_parameters() - select * select.transpose() * robot.inertial_parameters();
  sensitive.lower = Vector::Constant(6, -kInfinity);
  sensitive.upper = Vector::Constant(6, kInfinity);
  sensitive.start = select.transpose() * robot.inertial_parameters();
  CHECK_FALSE(pin_insensitive_directions(sensitive, reactions).has_value());
}
