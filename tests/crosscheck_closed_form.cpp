// Reaction wrenches against results that share no code with Newton-Euler: statics, the planar
// 2R arm's textbook equations, and the whole arm's momentum balance. Poses come from a forward
// kinematics written out below from the DH parameters (link.dh), not from cfw's placements.
#include "support.hpp"

#include <cfw/dynamics.hpp>
#include <cfw/trajectory.hpp>

#include <doctest/doctest.h>

#include <numbers>

using namespace cfw;

namespace {

using Matrix4 = Eigen::Matrix4d;

Matrix4 rot_z(double t) {
  Matrix4 m = Matrix4::Identity();
  m(0, 0) = std::cos(t), m(0, 1) = -std::sin(t), m(1, 0) = std::sin(t), m(1, 1) = std::cos(t);
  return m;
}
Matrix4 rot_x(double t) {
  Matrix4 m = Matrix4::Identity();
  m(1, 1) = std::cos(t), m(1, 2) = -std::sin(t), m(2, 1) = std::sin(t), m(2, 2) = std::cos(t);
  return m;
}
Matrix4 translation(double x, double y, double z) {
  Matrix4 m = Matrix4::Identity();
  m(0, 3) = x, m(1, 3) = y, m(2, 3) = z;
  return m;
}

// Base-frame poses at joint values q: each joint frame J_i (z on the joint axis, origin where
// cfw reports the reaction), each link frame L_i, and each link's mass centre.
struct Poses {
  std::vector<Matrix4> joint, link;
  std::vector<Vector3> com;
};

Poses forward_kinematics(const Robot& robot, const Vector& q) {
  Poses poses;
  Matrix4 t = Matrix4::Identity();  // L_{i-1}
  for (Index i = 0; i < robot.joint_count(); ++i) {
    const Link& link = robot.links[i];
    REQUIRE(link.dh);
    const DhParameters& dh = *link.dh;
    const bool revolute = link.joint == JointType::revolute;
    const double theta = dh.theta + (revolute ? q[i] : 0), b = dh.b + (revolute ? 0 : q[i]);
    if (dh.convention == DhConvention::standard) {
      // F_i (= L_{i-1}) is the joint frame; F_{i+1} = F_i Rz(theta) Tz(b) Tx(a) Rx(alpha).
      poses.joint.push_back(t);
      t = t * rot_z(theta) * translation(0, 0, b) * translation(dh.a, 0, 0) * rot_x(dh.alpha);
    } else {
      // Craig: F_i = F_{i-1} Rx(alpha) Tx(a) Rz(theta) Tz(b) moves with q; J_i is F_i at q = 0.
      const Matrix4 to_axis = t * rot_x(dh.alpha) * translation(dh.a, 0, 0);
      poses.joint.push_back(to_axis * rot_z(dh.theta) * translation(0, 0, dh.b));
      t = to_axis * rot_z(theta) * translation(0, 0, b);
    }
    poses.link.push_back(t);
    poses.com.push_back(t.topLeftCorner<3, 3>() * link.com + t.topRightCorner<3, 1>());
  }
  return poses;
}

Matrix3 rotation(const Matrix4& t) { return t.topLeftCorner<3, 3>(); }
Vector3 origin(const Matrix4& t) { return t.topRightCorner<3, 1>(); }

double total_mass(const Robot& robot) {
  double m = 0;
  for (const Link& link : robot.links) m += link.mass;
  return m;
}

std::vector<std::string> test_robot_files() { return {"puma560.yaml", "ur5.yaml", "kr16_2.yaml", "planar2r.yaml"}; }

Robot shipped(const std::string& name) { return load_robot(test::source_path("data/robots/" + name)); }

// A smooth motion through the whole workspace: q_j(t) = c_j + A_j sin(w_j t + p_j), with its
// exact derivatives (what cfw is given) and the positions alone (what the finite differences see).
struct SmoothMotion {
  Vector centre, amplitude, frequency, phase;
  SmoothMotion(Index joints, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    centre = Vector::NullaryExpr(joints, [&] { return u(rng); });
    amplitude = Vector::NullaryExpr(joints, [&] { return 1 + 0.5 * u(rng); });
    frequency = Vector::NullaryExpr(joints, [&] { return 2 + u(rng); });  // rad/s
    phase = Vector::NullaryExpr(joints, [&] { return std::numbers::pi * u(rng); });
  }
  Vector q(double t) const { return centre + amplitude.cwiseProduct(argument(t).array().sin().matrix()); }
  Vector qd(double t) const {
    return amplitude.cwiseProduct(frequency).cwiseProduct(argument(t).array().cos().matrix());
  }
  Vector qdd(double t) const {
    return -amplitude.cwiseProduct(frequency.cwiseAbs2()).cwiseProduct(argument(t).array().sin().matrix());
  }
  Vector argument(double t) const { return frequency * t + phase; }
};

Vector3 vee(const Matrix3& s) { return Vector3(s(2, 1) - s(1, 2), s(0, 2) - s(2, 0), s(1, 0) - s(0, 1)) / 2; }

}  // namespace

TEST_CASE("closed form: at rest every joint carries the weight of the links it supports, and its moment") {
  // With qd = qdd = 0 the links beyond joint i are in equilibrium under the reaction and their
  // weights: f_i = -sum_k m_k g and n_i = -sum_k (c_k - p_i) x m_k g (k >= i), p_i joint i's
  // origin, both in the base frame; cfw reports them in J_i's axes.
  std::vector<std::pair<std::string, Robot>> robots;
  for (const auto& name : test_robot_files()) robots.emplace_back(name, shipped(name));
  robots.emplace_back("random 7-link arm (both DH conventions, prismatic joints)", test::random_robot(7, 21, true));
  for (const auto& [name, robot] : robots) {
    const Index n = robot.joint_count();
    const Vector zero = Vector::Zero(n);
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
    double worst = 0;
    for (int trial = 0; trial < 20; ++trial) {
      const Vector q = Vector::NullaryExpr(n, [&] { return u(rng); });
      const Poses poses = forward_kinematics(robot, q);
      const auto wrenches = reaction_wrenches(robot, q, zero, zero);
      for (Index i = 0; i < n; ++i) {
        Vector3 force = Vector3::Zero(), moment = Vector3::Zero();
        double supported = 0, lever = 0;
        for (Index k = i; k < n; ++k) {
          const Vector3 weight = robot.links[k].mass * robot.gravity;
          const Vector3 arm = poses.com[k] - origin(poses.joint[i]);
          force -= weight;
          moment -= arm.cross(weight);
          supported += robot.links[k].mass;
          lever = std::max(lever, arm.norm());
        }
        const Matrix3 axes = rotation(poses.joint[i]);
        const Vector3 f = wrenches[i].head<3>(), m = wrenches[i].tail<3>();
        INFO(name << ", trial " << trial << ", joint " << i + 1);
        // Magnitude: exactly the supported weight (direction from the kinematics below).
        CHECK(f.norm() == doctest::Approx(supported * robot.gravity.norm()).epsilon(1e-12));
        // Round-off only: relative 1e-12 of the weight and of weight x the longest lever.
        const double scale = supported * robot.gravity.norm();
        CHECK((axes * f - force).norm() <= 1e-12 * scale);
        CHECK((axes * m - moment).norm() <= 1e-12 * scale * std::max(lever, 1.0));
        worst = std::max({worst, (axes * f - force).norm() / scale,
                          (axes * m - moment).norm() / (scale * std::max(lever, 1.0))});
      }
    }
    MESSAGE(name << ": static reactions, max relative difference " << worst);
  }
}

TEST_CASE("closed form: the planar 2R arm's full reaction wrenches at both joints along a cycloidal motion") {
  // data/robots/planar2r.yaml, written out: joint axes along z (horizontal), gravity -g y.
  const double a1 = 1.0, m1 = 3.0, lc1 = 0.5, I1 = 0.2525;             // link 1: COM half-way
  const double a2 = 0.5, b2 = 0.05, m2 = 1.5, lc2 = 0.25, I2 = 0.0325;  // link 2, 0.05 m in front
  const double g = 9.81;
  const Robot robot = shipped("planar2r.yaml");
  REQUIRE(robot.joint_count() == 2);
  CHECK(robot.gravity == Vector3(0, -g, 0));
  CHECK(robot.links[0].dh->a == a1);
  CHECK(robot.links[1].dh->a == a2);
  CHECK(robot.links[1].dh->b == b2);
  CHECK(robot.links[0].mass == m1);
  CHECK(robot.links[1].mass == m2);
  CHECK(robot.links[0].com == Vector3(lc1 - a1, 0, 0));
  CHECK(robot.links[1].com == Vector3(lc2 - a2, 0, 0));
  CHECK(robot.links[0].inertia_com(2, 2) == I1);
  CHECK(robot.links[1].inertia_com(2, 2) == I2);

  // Joint 1 sweeps -90 -> 120 deg in 2 s, joint 2 30 -> -150 deg in 1.5 s and then rests.
  const double deg = std::numbers::pi / 180;
  const Trajectory motion = cycloidal_trajectory({{-90 * deg, 120 * deg, 2.0}, {30 * deg, -150 * deg, 1.5}}, 401);
  double worst = 0;
  for (Index s = 0; s < motion.sample_count(); ++s) {
    const double q1 = motion.q(s, 0), q2 = motion.q(s, 1), w1 = motion.qd(s, 0), w2 = motion.qd(s, 1);
    const double al1 = motion.qdd(s, 0), al2 = motion.qdd(s, 1);
    const double c1 = std::cos(q1), s1 = std::sin(q1), c12 = std::cos(q1 + q2), s12 = std::sin(q1 + q2);
    const double w12 = w1 + w2, al12 = al1 + al2;
    // Accelerations in the plane (base axes): link 1's COM, joint 2's origin, link 2's COM.
    const double ac1x = lc1 * (-al1 * s1 - w1 * w1 * c1), ac1y = lc1 * (al1 * c1 - w1 * w1 * s1);
    const double ao2x = a1 * (-al1 * s1 - w1 * w1 * c1), ao2y = a1 * (al1 * c1 - w1 * w1 * s1);
    const double ac2x = ao2x + lc2 * (-al12 * s12 - w12 * w12 * c12);
    const double ac2y = ao2y + lc2 * (al12 * c12 - w12 * w12 * s12);
    // Joint 2 carries link 2: F2 = m2 (a_c2 - g). Its moment about joint 2's origin is the COM's
    // lever (lc2 c12, lc2 s12, b2) x F2 plus I2 al12 about z: the out-of-plane lever b2 bends.
    const double f2x = m2 * ac2x, f2y = m2 * (ac2y + g);
    const double n2x = -b2 * f2y, n2y = b2 * f2x, n2z = lc2 * (c12 * f2y - s12 * f2x) + I2 * al12;
    // Joint 1 carries both: link 1's own m1 (a_c1 - g) plus F2, and moments about the base origin:
    // link 1's lever x its force, I1 al1, joint 2's moment, and joint 2's lever (a1 c1, a1 s1, 0) x F2.
    const double g1x = m1 * ac1x, g1y = m1 * (ac1y + g);
    const double f1x = g1x + f2x, f1y = g1y + f2y;
    const double n1x = n2x, n1y = n2y;
    const double n1z = lc1 * (c1 * g1y - s1 * g1x) + I1 * al1 + n2z + a1 * (c1 * f2y - s1 * f2x);

    const auto wrench = reaction_wrenches(robot, motion.q.row(s).transpose(), motion.qd.row(s).transpose(),
                                          motion.qdd.row(s).transpose());
    // J_1 is the base frame; J_2 = F_2 is turned by q1 about z.
    Wrench expected1, expected2;
    expected1 << f1x, f1y, 0, n1x, n1y, n1z;
    expected2 << c1 * f2x + s1 * f2y, -s1 * f2x + c1 * f2y, 0, c1 * n2x + s1 * n2y, -s1 * n2x + c1 * n2y, n2z;
    INFO("sample " << s << ", t = " << motion.time[s]);
    // Same arithmetic in another order: round-off only.
    CHECK((wrench[0] - expected1).norm() <= 1e-12 * expected1.norm());
    CHECK((wrench[1] - expected2).norm() <= 1e-12 * expected2.norm());
    worst = std::max({worst, (wrench[0] - expected1).norm() / expected1.norm(),
                      (wrench[1] - expected2).norm() / expected2.norm()});
  }
  MESSAGE("planar 2R along the cycloidal motion: max relative difference " << worst);
}

TEST_CASE("closed form: the base reaction is the rate of change of the arm's momentum, less gravity") {
  // Newton and Euler for the whole arm: joint 1's reaction (on link 1, at J_1's origin) and the
  // links' weights are the only external wrenches, so in the base frame, about its origin,
  //   f = dP/dt - M g,  n = dL/dt - sum_k c_k x m_k g,
  // with P = sum m_k v_k and L = sum (R_k I_k R_k^T w_k + c_k x m_k v_k). Velocities come from
  // central differences of the forward kinematics' COM positions and orientations
  // (skew(w) = dR/dt R^T), and the rates from central differences of P and L: no Newton-Euler.
  //
  // Step h = 5e-5 s. The nested central differences err by the truncation ~h^2/6 |x'''| of each
  // (joint frequencies up to 3 rad/s, amplitudes up to 1.5 rad or m: x''' up to ~100 m/s^3, so
  // ~4e-8 m/s^2 per difference) plus the round-off eps |x| / h^2 ~ 2e-16 / 2.5e-9 ~ 1e-7 m/s^2 at
  // worst: ~1e-8 of g. Measured on these robots: the worst difference falls as h^2 from
  // h = 4e-4 (3e-6 of M g) to 1e-4 (1.8e-7), is smallest near 5e-5 (5e-8) and grows again below
  // (round-off). The tolerance, 1e-6 of the wrench scale (M |g|, and M |g| x 1 m for moments),
  // leaves a factor of 20 over the worst case (the random arm) and 60 over the shipped robots.
  const double h = 5e-5, tolerance = 1e-6;
  std::vector<std::pair<std::string, Robot>> robots;
  for (const auto& name : test_robot_files()) robots.emplace_back(name, shipped(name));
  robots.emplace_back("random 7-link arm (both DH conventions, prismatic joints)", test::random_robot(7, 22, true));
  for (const auto& [name, robot] : robots) {
    const Index n = robot.joint_count();
    const SmoothMotion motion(n, 9);
    const double mass = total_mass(robot);
    // Linear and angular momentum (about the base origin) at time t, velocities by differences.
    const auto momentum = [&](double t, Vector3& linear, Vector3& angular) {
      const Poses before = forward_kinematics(robot, motion.q(t - h)), now = forward_kinematics(robot, motion.q(t)),
                  after = forward_kinematics(robot, motion.q(t + h));
      linear.setZero();
      angular.setZero();
      for (Index k = 0; k < n; ++k) {
        const Link& link = robot.links[k];
        const Vector3 v = (after.com[k] - before.com[k]) / (2 * h);
        const Matrix3 r = rotation(now.link[k]);
        const Vector3 w = vee((rotation(after.link[k]) - rotation(before.link[k])) / (2 * h) * r.transpose());
        linear += link.mass * v;
        angular += r * link.inertia_com * r.transpose() * w + now.com[k].cross(link.mass * v);
      }
    };
    double worst_force = 0, worst_moment = 0;
    for (int sample = 0; sample < 25; ++sample) {
      const double t = 0.1 * sample;
      Vector3 p_before, l_before, p_after, l_after;
      momentum(t - h, p_before, l_before);
      momentum(t + h, p_after, l_after);
      const Vector3 p_rate = (p_after - p_before) / (2 * h), l_rate = (l_after - l_before) / (2 * h);
      const Poses poses = forward_kinematics(robot, motion.q(t));
      Vector3 gravity_moment = Vector3::Zero();
      for (Index k = 0; k < n; ++k) gravity_moment += poses.com[k].cross(robot.links[k].mass * robot.gravity);
      const Vector3 force = p_rate - mass * robot.gravity, moment = l_rate - gravity_moment;

      // cfw's joint-1 wrench, from J_1's axes to the base's, and its moment moved to the base origin.
      const Wrench w = reaction_wrenches(robot, motion.q(t), motion.qd(t), motion.qdd(t))[0];
      const Matrix3 axes = rotation(poses.joint[0]);
      const Vector3 f = axes * w.head<3>(), m = axes * w.tail<3>() + origin(poses.joint[0]).cross(f);
      const double scale = mass * robot.gravity.norm();
      INFO(name << ", t = " << t);
      CHECK((f - force).norm() <= tolerance * scale);
      CHECK((m - moment).norm() <= tolerance * scale * 1.0);
      worst_force = std::max(worst_force, (f - force).norm() / scale);
      worst_moment = std::max(worst_moment, (m - moment).norm() / scale);
    }
    MESSAGE(name << ": momentum balance, max difference / (M g): force " << worst_force << ", moment (per m) "
                 << worst_moment);
  }
}
