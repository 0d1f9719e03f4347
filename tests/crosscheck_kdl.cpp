// cfw's Newton-Euler against an independent implementation: Orocos KDL's ChainIdSolver_RNE
// (Featherstone's recursive Newton-Euler), a test-only dependency.
//
// The KDL chains are built here from each link's DH parameters (link.dh), not from the
// placements cfw derives from them, so a slip in cfw's DH conventions shows up as a mismatch.
// In KDL a segment's joint acts at the segment's root, before the segment's f_tip, and the
// segment's inertia is given in its tip frame:
//   standard DH: joint i turns about z of F_i, then F_{i+1} = Rz(theta) Tz(b) Tx(a) Rx(alpha):
//     one segment, f_tip = Frame::DH(a, alpha, b, theta); its tip frame is the link frame.
//   modified DH (Craig): F_i = Rx(alpha) Tx(a) Rz(theta) Tz(b) from F_{i-1}, and the joint acts at
//     the end, about z of F_i: a fixed segment with f_tip = Frame::DH_Craig1989(a, alpha, b,
//     theta), then the joint's segment with an identity tip, carrying the inertia.
//   no DH (a URDF robot): a fixed segment joint_placement, then the joint's segment with
//     f_tip = link_placement (this path necessarily trusts cfw's URDF placements).
// KDL::RigidBodyInertia(m, c, Ic) takes the vector from the tip frame's origin to the mass centre
// and the rotational inertia about the mass centre in tip axes: exactly cfw's com and
// inertia_com. RotationalInertia's arguments are Ixx, Iyy, Izz, Ixy, Ixz, Iyz (tensor entries).
//
// ChainIdSolver_RNE returns joint torques only: the wrench it computes per segment (the one
// transmitted through the segment's joint) is a private member, and no other solver of KDL 1.5
// reports joint reaction wrenches (the Vereshchagin solver's constraint forces belong to
// Cartesian constraints on the end effector, its link bias forces are not reactions). To read them,
// the last test inserts six virtual joints (TransX, TransY, TransZ, RotX, RotY, RotZ), held at
// zero position, velocity and acceleration, with zero mass and identity tips, at each joint
// frame J_i. They do not change the motion; the effort of each is one component of the wrench
// transmitted to everything beyond it, i.e. the reaction at J_i's origin in J_i's axes.
#include "kdl_chain.hpp"
#include "support.hpp"

#include <cfw/dynamics.hpp>

#include <doctest/doctest.h>
#include <kdl/chain.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/rotationalinertia.hpp>
#include <kdl/segment.hpp>

#include <algorithm>
#include <filesystem>

using namespace cfw;

namespace {

using test::kdl_chain;
using test::kdl_vector;

// KDL's joint efforts at one state; with probes, the virtual joints' zeros are interleaved.
Vector kdl_efforts(const Robot& robot, bool probes, const Vector& q, const Vector& qd, const Vector& qdd) {
  const KDL::Chain chain = kdl_chain(robot, probes);  // the solver keeps a reference: keep it alive
  KDL::ChainIdSolver_RNE solver(chain, kdl_vector(robot.gravity));
  const unsigned stride = probes ? 7 : 1;
  const unsigned n = chain.getNrOfJoints();
  REQUIRE(n == stride * robot.links.size());
  KDL::JntArray kq(n), kqd(n), kqdd(n), torques(n);  // zero-initialised: probes stay at rest
  for (Index i = 0; i < robot.joint_count(); ++i) {
    const unsigned j = stride * i + stride - 1;  // the real joint comes after its probes
    kq(j) = q[i];
    kqd(j) = qd[i];
    kqdd(j) = qdd[i];
  }
  const KDL::Wrenches external(chain.getNrOfSegments(), KDL::Wrench::Zero());
  REQUIRE(solver.CartToJnt(kq, kqd, kqdd, external, torques) >= 0);
  return torques.data;
}

// The tests' random states (tests/support.hpp), one column per state.
struct States {
  Matrix q, qd, qdd;
  explicit States(const Trajectory& t) : q(t.q.transpose()), qd(t.qd.transpose()), qdd(t.qdd.transpose()) {}
  Index count() const { return q.cols(); }
};

// Largest relative difference |tau_cfw - tau_kdl| / |tau_kdl| over 50 random states.
double max_torque_difference(const Robot& robot, unsigned seed) {
  double worst = 0;
  const States s(test::random_states(robot.joint_count(), 50, seed));
  for (Index k = 0; k < s.count(); ++k) {
    const auto wrenches = reaction_wrenches(robot, s.q.col(k), s.qd.col(k), s.qdd.col(k));
    Vector tau(robot.joint_count());
    for (Index i = 0; i < robot.joint_count(); ++i) tau[i] = drive_effort(robot.links[i].joint, wrenches[i]);
    worst = std::max(worst, test::relative_difference(tau, kdl_efforts(robot, false, s.q.col(k), s.qd.col(k), s.qdd.col(k))));
  }
  return worst;
}

// The same for all six components of every reaction wrench, read from the probes.
double max_wrench_difference(const Robot& robot, unsigned seed) {
  double worst = 0;
  const Index n = robot.joint_count();
  const States s(test::random_states(n, 50, seed));
  for (Index k = 0; k < s.count(); ++k) {
    const auto wrenches = reaction_wrenches(robot, s.q.col(k), s.qd.col(k), s.qdd.col(k));
    const Vector efforts = kdl_efforts(robot, true, s.q.col(k), s.qd.col(k), s.qdd.col(k));
    Vector ours(6 * n), theirs(6 * n);
    for (Index i = 0; i < n; ++i) {
      ours.segment<6>(6 * i) = wrenches[i];
      theirs.segment<6>(6 * i) = efforts.segment<6>(7 * i);
      // The real joint's effort is the probe's along its axis (z): a check of the probes.
      const Index axis = robot.links[i].joint == JointType::revolute ? moment_z : force_z;
      CHECK(efforts[7 * i + 6] == doctest::Approx(efforts[7 * i + axis]).epsilon(1e-12).scale(efforts.norm()));
    }
    worst = std::max(worst, test::relative_difference(ours, theirs));
  }
  return worst;
}

// Every robot shipped in data/robots, in a stable order; the four named ones must be among them.
std::vector<std::filesystem::path> shipped_robots() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(test::source_path("data/robots")))
    if (entry.path().extension() == ".yaml" || entry.path().extension() == ".urdf") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (const char* name : {"puma560.yaml", "ur5.yaml", "kr16_2.yaml", "planar2r.yaml"}) {
    INFO("data/robots/" << name);
    CHECK(std::find(files.begin(), files.end(), test::source_path("data/robots/") + name) != files.end());
  }
  return files;
}

// The same arm in modified DH (Craig): link i takes a_{i-1}, alpha_{i-1} of the standard table
// and keeps its own theta_i, b_i. Its frame is the standard F_{i+1} moved back by
// Tx(a_i) Rx(alpha_i), so its COM and inertia are re-expressed in it. The last link's
// Tx(a_n) Rx(alpha_n) would be left over as a tool transform: required to be the identity.
Robot to_modified_dh(const Robot& standard) {
  Robot modified = standard;
  double a_previous = 0, alpha_previous = 0;
  for (Link& link : modified.links) {
    REQUIRE(link.dh);
    REQUIRE(link.dh->convention == DhConvention::standard);
    const DhParameters s = *link.dh;
    set_dh_parameters(link, DhParameters{DhConvention::modified, a_previous, s.b, alpha_previous, s.theta});
    const Matrix3 rx = Eigen::AngleAxisd(s.alpha, Vector3::UnitX()).toRotationMatrix();
    link.com = Vector3(s.a, 0, 0) + rx * link.com;
    link.inertia_com = rx * link.inertia_com * rx.transpose();
    a_previous = s.a;
    alpha_previous = s.alpha;
  }
  REQUIRE(a_previous == 0);
  REQUIRE(alpha_previous == 0);
  return modified;
}

}  // namespace

TEST_CASE("kdl: drive torques of every shipped robot match KDL's ChainIdSolver_RNE on random states") {
  unsigned seed = 100;
  for (const auto& file : shipped_robots()) {
    const Robot robot = load_robot(file.string());
    const double worst = max_torque_difference(robot, ++seed);
    MESSAGE(file.filename().string() << ": max relative torque difference vs KDL " << worst);
    CHECK(worst < 1e-9);
  }
}

TEST_CASE("kdl: modified DH robots match KDL's Craig segments") {
  SUBCASE("random 7-link arms alternating standard and modified DH, with prismatic joints") {
    for (const unsigned seed : {11u, 12u, 13u}) {
      const Robot robot = test::random_robot(7, seed, true);
      const double worst = max_torque_difference(robot, seed);
      MESSAGE("random arm " << seed << ": max relative torque difference vs KDL " << worst);
      CHECK(worst < 1e-9);
    }
  }
  SUBCASE("the PUMA 560 rewritten in modified DH") {
    const Robot standard = load_robot(test::source_path("data/robots/puma560.yaml"));
    const Robot modified = to_modified_dh(standard);
    const double worst = max_torque_difference(modified, 7);
    MESSAGE("PUMA 560, modified DH: max relative torque difference vs KDL " << worst);
    CHECK(worst < 1e-9);
    // The two descriptions are one arm. The modified joint frame is the standard one turned by
    // theta_i about and moved by b_i along the axis, so the torques agree and the wrenches are
    // related by that change of frame: f' = Rz^T f, n' = Rz^T (n - b z x f).
    const States s(test::random_states(6, 20, 8));
    for (Index k = 0; k < s.count(); ++k) {
      const auto w = reaction_wrenches(standard, s.q.col(k), s.qd.col(k), s.qdd.col(k));
      const auto w_modified = reaction_wrenches(modified, s.q.col(k), s.qd.col(k), s.qdd.col(k));
      for (Index i = 0; i < 6; ++i) {
        const DhParameters& dh = *standard.links[i].dh;
        const Matrix3 rz_t = Eigen::AngleAxisd(dh.theta, Vector3::UnitZ()).toRotationMatrix().transpose();
        const Vector3 f = w[i].head<3>(), n = w[i].tail<3>();
        Wrench expected;
        expected << rz_t * f, rz_t * (n - Vector3(0, 0, dh.b).cross(f));
        INFO("joint " << i + 1);
        CHECK(test::relative_difference(w_modified[i], expected) < 1e-12);
      }
    }
  }
}

TEST_CASE("kdl: full reaction wrenches match KDL's, read through virtual joints at each joint frame") {
  unsigned seed = 200;
  for (const auto& file : shipped_robots()) {
    const Robot robot = load_robot(file.string());
    const double worst = max_wrench_difference(robot, ++seed);
    MESSAGE(file.filename().string() << ": max relative wrench difference vs KDL " << worst);
    CHECK(worst < 1e-9);
  }
  const Robot random = test::random_robot(7, 14, true);
  const double worst = max_wrench_difference(random, 14);
  MESSAGE("random arm (both conventions, prismatic joints): max relative wrench difference vs KDL " << worst);
  CHECK(worst < 1e-9);
  const Robot puma_modified = to_modified_dh(load_robot(test::source_path("data/robots/puma560.yaml")));
  const double worst_modified = max_wrench_difference(puma_modified, 15);
  MESSAGE("PUMA 560, modified DH: max relative wrench difference vs KDL " << worst_modified);
  CHECK(worst_modified < 1e-9);
}
