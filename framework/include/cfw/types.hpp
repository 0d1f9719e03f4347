// Numeric types shared by the kernel and every plugin.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstdint>

namespace cfw {

using Index = Eigen::Index;
using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
using VectorRef = Eigen::Ref<const Eigen::VectorXd>;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using SparseRowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;
using SparseMatrix = Eigen::SparseMatrix<double>;  // column-major: a model's map, O(nnz) per product

// Each link's ten inertial parameters, in this order, about the link frame L_i's origin
// (O_{i+1} in standard DH) and in its axes: mass, first moment m*c (3), inertia tensor entries
// Ixx Iyy Izz Ixy Iyz Ixz (off-diagonals are tensor entries, i.e. -sum m*x*y).
inline constexpr Index kLinkParameters = 10;
using LinkParameters = Eigen::Matrix<double, kLinkParameters, 1>;
// The entries of LinkParameters by name (p[inertial::xx]). Pinocchio orders the inertia entries
// as the lower triangle by rows (Ixx Ixy Iyy Ixz Iyz Izz); cfw puts the diagonal first.
namespace inertial {
enum : Index { mass = 0, mcx, mcy, mcz, xx, yy, zz, xy, yz, xz };
inline constexpr Index first_moment = mcx;  // segment<3>(first_moment): m c
inline constexpr Index moments = xx;        // segment<3>(moments): Ixx Iyy Izz
}  // namespace inertial

// Rows of a reaction wrench, in the joint's frame J_i (so row 2 / row 5 lie on the joint axis).
enum WrenchRow : Index { force_x = 0, force_y, force_z, moment_x, moment_y, moment_z };
inline constexpr Index kWrenchRows = 6;

}  // namespace cfw
