// A cfw robot as an Orocos KDL chain, built from each link's DH parameters (see the top of
// tests/crosscheck_kdl.cpp for the conventions). Shared by crosscheck_kdl and cfw_bench; KDL is a test and
// benchmark dependency only.
#pragma once

#include <cfw/robot.hpp>

#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/rotationalinertia.hpp>
#include <kdl/segment.hpp>

namespace cfw::test {

inline KDL::Vector kdl_vector(const Vector3& v) { return KDL::Vector(v.x(), v.y(), v.z()); }

inline KDL::Frame kdl_frame(const Placement& p) {
  const Matrix3& r = p.rotation;
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
                    kdl_vector(p.translation));
}

inline KDL::RigidBodyInertia kdl_inertia(const Link& link) {
  const Matrix3& i = link.inertia_com;
  return KDL::RigidBodyInertia(link.mass, kdl_vector(link.com),
                               KDL::RotationalInertia(i(0, 0), i(1, 1), i(2, 2), i(0, 1), i(0, 2), i(1, 2)));
}

// The six virtual joints of a wrench probe, in the order of cfw's wrench rows.
inline constexpr KDL::Joint::JointType kProbeJoints[6] = {KDL::Joint::TransX, KDL::Joint::TransY, KDL::Joint::TransZ,
                                                    KDL::Joint::RotX,   KDL::Joint::RotY,   KDL::Joint::RotZ};

// The robot as a KDL chain (conventions: top of tests/crosscheck_kdl.cpp); with `probes`, six virtual joints at every
// joint frame, just before the real joint.
inline KDL::Chain kdl_chain(const Robot& robot, bool probes = false) {
  KDL::Chain chain;
  for (const Link& link : robot.links) {
    const KDL::Joint joint(link.joint == JointType::revolute ? KDL::Joint::RotZ : KDL::Joint::TransZ);
    KDL::Frame before = KDL::Frame::Identity(), after = KDL::Frame::Identity();  // J_i in L_{i-1}; L_i in moved J_i
    bool fixed_segment = true;
    if (link.dh && link.dh->convention == DhConvention::standard) {
      after = KDL::Frame::DH(link.dh->a, link.dh->alpha, link.dh->b, link.dh->theta);
      fixed_segment = false;
    } else if (link.dh) {
      before = KDL::Frame::DH_Craig1989(link.dh->a, link.dh->alpha, link.dh->b, link.dh->theta);
    } else {
      before = kdl_frame(link.joint_placement);
      after = kdl_frame(link.link_placement);
    }
    if (fixed_segment) chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::Fixed), before));
    if (probes)
      for (const auto type : kProbeJoints) chain.addSegment(KDL::Segment(KDL::Joint(type), KDL::Frame::Identity()));
    chain.addSegment(KDL::Segment(joint, after, kdl_inertia(link)));
  }
  return chain;
}

}  // namespace cfw::test
