// Model: how the links' mass is parametrised by the design variables x.
#pragma once

#include <cfw/robot.hpp>
#include <cfw/types.hpp>

#include <string>
#include <vector>

namespace cfw {

// lower <= A x <= upper (rows may use +-infinity for one-sided constraints).
struct LinearConstraints {
  Matrix matrix;
  Vector lower, upper;
  std::vector<std::string> names;
  Index count() const { return matrix.rows(); }
};

// What a model gives for one robot. The stacked inertial parameters of all links are affine in
// the design variables: phi = map * x + offset (map is 10n x variables, sparse: a model with
// 10^5 variables costs O(nonzeros); objectives see phi, the kernel composes the map).
struct Parametrisation {
  SparseMatrix map;
  Vector offset;
  Vector lower, upper;  // variable bounds (+-infinity allowed)
  LinearConstraints linear;
  Vector start;         // equimomental to the original robot
  std::vector<std::string> variable_names;
  Index variable_count() const { return map.cols(); }
};

struct PointMass {
  double mass = 0;
  Vector3 position = Vector3::Zero();  // from the link frame L_i's origin, in L_i (F_{i+1} in standard DH)
};

class Model {
 public:
  virtual ~Model();
  // Builds the parametrisation for `robot`; throws InputError naming the link when the model
  // cannot represent it. Called once, before point_masses.
  virtual Parametrisation parametrise(const Robot& robot) = 0;
  // The point masses of one link for design x (empty for models without point masses).
  virtual std::vector<PointMass> point_masses(const VectorRef& x, Index link) const = 0;
};

}  // namespace cfw
