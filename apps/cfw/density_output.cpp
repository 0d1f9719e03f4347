#include "density_output.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <filesystem>

namespace cfw::density_output {

namespace {

// The voxels of a field on their bounding grid: integer cell indices from the lowest centre.
struct Grid {
  Vector3 lowest = Vector3::Zero();         // centre of cell (0, 0, 0)
  std::array<Index, 3> cells{0, 0, 0};
  std::vector<std::array<Index, 3>> index;  // per voxel
  Index flat(const std::array<Index, 3>& i) const { return i[0] + cells[0] * (i[1] + cells[1] * i[2]); }
};

Grid grid_of(const DensityField& field) {
  Grid grid;
  if (field.centres.empty()) return grid;
  grid.lowest = field.centres.front();
  for (const Vector3& c : field.centres) grid.lowest = grid.lowest.cwiseMin(c);
  for (const Vector3& c : field.centres) {
    std::array<Index, 3> i{};
    for (int axis = 0; axis < 3; ++axis) {
      i[axis] = static_cast<Index>(std::llround((c[axis] - grid.lowest[axis]) / field.voxel_size));
      grid.cells[axis] = std::max(grid.cells[axis], i[axis] + 1);
    }
    grid.index.push_back(i);
  }
  return grid;
}

}  // namespace

std::string stem(const std::string& link_name) {
  std::string out = link_name.empty() ? "link" : link_name;
  for (char& c : out)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_')) c = '_';
  return out;
}

std::vector<std::string> field_paths(const std::string& directory, const Robot& robot) {
  std::vector<std::string> paths;
  for (const Link& link : robot.links) paths.push_back((std::filesystem::path(directory) / (stem(link.name) + ".vti")).string());
  return paths;
}

std::vector<std::string> figure_stems(const Robot& robot) {
  std::vector<std::string> stems;
  for (const Link& link : robot.links) stems.push_back("density_" + stem(link.name));
  return stems;
}

std::string vti(const DensityField& field) {
  const Grid grid = grid_of(field);
  const Index count = grid.cells[0] * grid.cells[1] * grid.cells[2];
  std::vector<double> density(static_cast<std::size_t>(count), 0.0);
  std::vector<int> inside(static_cast<std::size_t>(count), 0);
  for (std::size_t v = 0; v < grid.index.size(); ++v) {
    density[static_cast<std::size_t>(grid.flat(grid.index[v]))] = field.density[static_cast<Index>(v)];
    inside[static_cast<std::size_t>(grid.flat(grid.index[v]))] = 1;
  }
  const Vector3 corner = grid.lowest - Vector3::Constant(field.voxel_size / 2);
  const std::string extent = fmt::format("0 {} 0 {} 0 {}", grid.cells[0], grid.cells[1], grid.cells[2]);
  std::string out = fmt::format(
      "<?xml version=\"1.0\"?>\n<!-- cfw density field, region: {}, kept mass {:.17g} kg, rho_max {:.17g} kg/m^3 "
      "(0: none); coordinates in the link frame (m) -->\n"
      "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
      "  <ImageData WholeExtent=\"{}\" Origin=\"{:.17g} {:.17g} {:.17g}\" Spacing=\"{:.17g} {:.17g} {:.17g}\">\n"
      "    <Piece Extent=\"{}\">\n      <CellData Scalars=\"density\">\n"
      "        <DataArray type=\"Float64\" Name=\"density\" format=\"ascii\">\n",
      field.region, field.kept_mass, field.density_max, extent, corner.x(), corner.y(), corner.z(), field.voxel_size,
      field.voxel_size, field.voxel_size, extent);
  for (std::size_t c = 0; c < density.size(); ++c) out += fmt::format("{:.17g}{}", density[c], (c + 1) % 8 ? " " : "\n");
  out += "\n        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"inside\" format=\"ascii\">\n";
  for (std::size_t c = 0; c < inside.size(); ++c) out += fmt::format("{}{}", inside[c], (c + 1) % 32 ? " " : "\n");
  out += "\n        </DataArray>\n      </CellData>\n    </Piece>\n  </ImageData>\n</VTKFile>\n";
  return out;
}

plot::Drawing drawing(const Robot& robot, const OptimizationResult& result) {
  static const char* const kAxes = "xyz";
  plot::Drawing out;
  for (Index i = 0; i < robot.joint_count(); ++i) {
    const std::optional<DensityField>& field = result.links[static_cast<std::size_t>(i)].density;
    if (!field) continue;
    const Grid grid = grid_of(*field);
    const std::string name = figure_stems(robot)[static_cast<std::size_t>(i)];
    std::string commands = fmt::format(
        "set multiplot layout 1,3 title {}\nset size ratio -1\nset palette defined (0 'white', 1 '#fdd49e', 2 "
        "'#ef6548', 3 '#7f0000')\nset cblabel 'kg/m^2'\n",
        plot::quote(fmt::format("link {}: density integrated along each axis ({}, voxels of {:g} m)",
                                robot.links[static_cast<std::size_t>(i)].name, field->region, field->voxel_size)));
    for (int along = 0; along < 3; ++along) {
      const int u = (along + 1) % 3, v = (along + 2) % 3;
      // Sum over the projected axis: kg/m^2 on the (u, v) cells.
      Matrix areal = Matrix::Zero(grid.cells[u], grid.cells[v]);
      for (std::size_t k = 0; k < grid.index.size(); ++k)
        areal(grid.index[k][u], grid.index[k][v]) += field->density[static_cast<Index>(k)] * field->voxel_size;
      std::string data;
      for (Index a = 0; a < areal.rows(); ++a) {
        for (Index b = 0; b < areal.cols(); ++b)
          data += fmt::format("{:.9g} {:.9g} {:.9g}\n", grid.lowest[u] + a * field->voxel_size,
                              grid.lowest[v] + b * field->voxel_size, areal(a, b));
        data += "\n";
      }
      const std::string file = fmt::format("{}_{}.dat", name, kAxes[along]);
      out.files.emplace_back(file, data);
      commands += fmt::format("set title 'along {}'\nset xlabel '{} (m)'\nset ylabel '{} (m)'\nplot {} using 1:2:3 with "
                              "image notitle\n",
                              kAxes[along], kAxes[u], kAxes[v], plot::quote(file));
    }
    out.figures.emplace_back(name, commands + "unset multiplot\n");
  }
  return out;
}

}  // namespace cfw::density_output
