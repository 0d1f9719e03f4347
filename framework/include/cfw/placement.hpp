// A rigid transform between frames.
#pragma once

#include <cfw/types.hpp>

namespace cfw {

// A rigid transform: a frame's axes (columns of `rotation`) and origin, in its parent frame.
struct Placement {
  Matrix3 rotation = Matrix3::Identity();
  Vector3 translation = Vector3::Zero();
  Placement operator*(const Placement& child) const {
    return {rotation * child.rotation, translation + rotation * child.translation};
  }
  Vector3 operator*(const Vector3& point) const { return translation + rotation * point; }
  Placement inverse() const { return {rotation.transpose(), -(rotation.transpose() * translation)}; }
};

}  // namespace cfw
