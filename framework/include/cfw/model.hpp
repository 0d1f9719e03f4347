// Model: how the links' mass is parametrised by the design variables x.
#pragma once

#include <cfw/robot.hpp>
#include <cfw/types.hpp>

#include <optional>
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

// A link's material as densities on a voxel grid (models whose variables are densities, e.g. the
// density plugin): what the report, result.json and --density-out show of it.
struct DensityField {
  double voxel_size = 0;         // m: each voxel is a solid cube of this edge, axis-aligned in L_i
  std::vector<Vector3> centres;  // in L_i
  Vector density;                // kg/m^3 per voxel, for the design asked
  double kept_mass = 0;          // kg of the link kept as given (its structure), not in the field
  double density_max = 0;        // kg/m^3, the bound on each voxel; 0: none
  std::string region;            // what was voxelised: "collision", "visual", "paper box", ...

  Index voxel_count() const { return density.size(); }
  double field_mass() const { return density.sum() * voxel_size * voxel_size * voxel_size; }  // kg, kept mass excluded
  // The share of voxels holding material: density above 1e-3 of rho_max (or, unbounded, of the
  // densest voxel); solvers leave empty voxels at round-off, not at zero.
  double filled_share() const {
    if (density.size() == 0) return 0;
    const double full = density_max > 0 ? density_max : density.maxCoeff();
    return full > 0 ? static_cast<double>((density.array() > 1e-3 * full).count()) / static_cast<double>(density.size()) : 0;
  }
};

// A variant of a model whose every design is physically realizable (e.g. non-negative point
// masses), suggested to the user when an optimum is not: the model option that selects it and
// what it does ("restricts the design to ...").
struct RealizableVariant {
  std::string option, value, description;
};

class Model {
 public:
  virtual ~Model();
  // Builds the parametrisation for `robot`; throws InputError naming the link when the model
  // cannot represent it. Called once, before point_masses.
  virtual Parametrisation parametrise(const Robot& robot) = 0;
  // The point masses of one link for design x (empty for models without point masses).
  virtual std::vector<PointMass> point_masses(const VectorRef& x, Index link) const = 0;
  // The density field of one link for design x (none for models without one).
  virtual std::optional<DensityField> density_field(const VectorRef& x, Index link) const;
  // The realizable variant of this model, when it has one and is not it already (the default:
  // none). Called after parametrise().
  virtual std::optional<RealizableVariant> realizable_variant() const { return std::nullopt; }
};

}  // namespace cfw
