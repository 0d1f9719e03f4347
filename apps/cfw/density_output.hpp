// A density model's design as files (cfw run --density-out DIR): per link the density field as VTK
// image data (LINK.vti, opened by ParaView) and, with --plot, a figure of its three projections.
#pragma once

#include "plot.hpp"

#include <cfw/model.hpp>
#include <cfw/optimization.hpp>
#include <cfw/robot.hpp>

#include <string>
#include <vector>

namespace cfw::density_output {

// The file stem of a link's outputs: its name with anything but letters, digits, '-' and '_' as '_'.
std::string stem(const std::string& link_name);
// DIR/STEM.vti of every link.
std::vector<std::string> field_paths(const std::string& directory, const Robot& robot);
// The figure stems in the --plot directory: density_STEM.
std::vector<std::string> figure_stems(const Robot& robot);

// VTK XML ImageData: one cell per voxel of the field's bounding grid (origin at its lower corner,
// spacing the voxel size, in the link frame L_i); cell arrays `density` (kg/m^3, 0 outside the
// region) and `inside` (1 for the region's voxels).
std::string vti(const DensityField& field);

// Per link, the density integrated along each axis (kg/m^2) over the other two: three panels.
plot::Drawing drawing(const Robot& robot, const OptimizationResult& result);

}  // namespace cfw::density_output
