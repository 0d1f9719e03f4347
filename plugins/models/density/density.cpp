// Density model (issue 13): each link's mass is material inside a region of its frame, at a density
// rho (kg/m^3) per voxel of the region. Each voxel is a solid cube of edge h at its centre c, so its
// ten inertial parameters are rho h^3 (those of a unit point mass at c, plus h^2/6 on each moment
// of inertia): phi is linear in rho, the problem stays convex, and every design with rho >= 0 is a
// real body (a union of solid cubes). The solver's variable for a voxel is its mass rho h^3 (kg):
// the same design, on the scale of the point models' masses, where the bounds, rows and the
// certificate's tolerances are in kg rather than in kg/m^3 times h^3 ~ 1e-6 (which did not certify).
//
// Region: the link's geometry (URDF <collision>/<visual>, YAML `geometry:`), or the paper's box
// (the seven-point model's, eqs. 11-13) for robots without geometry. A share `keep` of the link
// stays as given (its structure: offset keep * phi_original); the rest, within the total-mass
// bounds, is placed in the voxels at 0 <= rho <= rho_max. Start: a uniform density holding the
// redistributed share of the original mass.
#include "../cloud/point_set.hpp"

#include <cfw/error.hpp>
#include <cfw/geometry.hpp>
#include <cfw/plugin.hpp>

#include <Eigen/SparseCore>
#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

namespace {

using cfw::Index;
using cfw::Vector;
using cfw::Vector3;

// The ten parameters of a solid cube of edge h and unit mass centred at c, about L_i's origin.
cfw::point_set::LinkParameters unit_voxel_parameters(const Vector3& centre, double h) {
  cfw::point_set::LinkParameters p = cfw::point_set::unit_point_parameters(centre);
  p.segment<3>(cfw::inertial::moments).array() += h * h / 6;  // the cube's own moments about its centre: m h^2 / 6
  return p;
}

std::vector<cfw::OptionSpec> density_options() {
  std::vector<cfw::OptionSpec> options{
      {"region", cfw::OptionType::choice, "geometry",
       "where the material may go: each link's geometry (URDF <collision>/<visual>, YAML geometry:), or the paper's "
       "box of the seven-point model (paper_box) for robots without geometry",
       {"geometry", "paper_box"}},
      {"resolution", cfw::OptionType::real, "0.02", "voxel edge (m)", {}, cfw::above(0, 10)},
      {"rho_max", cfw::OptionType::real, "0",
       "largest material density (kg/m^3; aluminium 2700, steel 7850); 0: no bound", {}, cfw::at_least(0, 1e6)},
      {"keep", cfw::OptionType::real, "0",
       "share of each link kept as given (its structure); the rest of its mass is placed in the voxels", {},
       cfw::at_least(0, 1)}};
  for (cfw::OptionSpec& spec : cfw::point_set::mass_options())
    if (spec.name != "nonnegative") options.push_back(spec);
  return options;
}

class DensityModel final : public cfw::Model {
 public:
  explicit DensityModel(const cfw::Options& options)
      : paper_box_(options.text("region") == "paper_box"),
        resolution_(options.real("resolution")),
        density_max_(options.real("rho_max")),
        keep_(options.real("keep")),
        mass_min_factor_(options.real("mass_min_factor")),
        mass_max_factor_(options.real("mass_max_factor")) {
    cfw::point_set::check_mass_factors("density", mass_min_factor_, mass_max_factor_);
  }

  static cfw::PluginInfo info() {
    return {cfw::PluginKind::model, "density", "1.0.0",
            "material density of each voxel of each link's geometry (or the paper's box): buildable designs",
            density_options(), ""};
  }

  cfw::Parametrisation parametrise(const cfw::Robot& robot) override {
    const Index n = robot.joint_count();
    grids_.clear();
    regions_.clear();
    original_masses_.clear();
    first_.assign(n + 1, 0);
    for (Index i = 0; i < n; ++i) {
      const cfw::Link& link = robot.links[i];
      original_masses_.push_back(link.mass);
      regions_.push_back(region(link));
      grids_.push_back(cfw::voxelize(regions_.back(), resolution_, fmt::format("model density: link '{}'", link.name)));
      if (grids_.back().centres.empty())
        throw cfw::InputError(fmt::format("model density: link '{}': no voxel of {} m fits in its {}: use a finer "
                                          "resolution",
                                          link.name, resolution_, regions_.back().origin));
      first_[i + 1] = first_[i] + static_cast<Index>(grids_.back().centres.size());
    }
    const Index nx = first_[n];
    const double infinity = std::numeric_limits<double>::infinity();

    cfw::Parametrisation p;
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(static_cast<std::size_t>(nx) * cfw::kLinkParameters);
    p.offset = Vector::Zero(n * cfw::kLinkParameters);
    p.lower = Vector::Zero(nx);
    p.upper.resize(nx);
    p.linear.matrix = cfw::Matrix::Zero(n, nx);
    p.linear.lower.resize(n);
    p.linear.upper.resize(n);
    p.start.resize(nx);
    for (Index i = 0; i < n; ++i) {
      const cfw::Link& link = robot.links[i];
      const cfw::VoxelGrid& grid = grids_[i];
      const double h = grid.size, cell = h * h * h;
      for (std::size_t v = 0; v < grid.centres.size(); ++v) {
        const Index column = first_[i] + static_cast<Index>(v);
        const auto parameters = unit_voxel_parameters(grid.centres[v], h);
        for (Index k = 0; k < cfw::kLinkParameters; ++k)
          entries.emplace_back(i * cfw::kLinkParameters + k, column, parameters[k]);
        p.variable_names.push_back(fmt::format("{}.voxel{}", link.name, v + 1));
      }
      const auto original = cfw::link_parameters(link.mass, link.com, link.inertia_com);
      p.offset.segment<10>(i * cfw::kLinkParameters) = keep_ * original;
      // The total mass keep m + h^3 sum(rho) within the factors: a row on the voxels' share.
      const double kept = keep_ * link.mass, volume = grid.volume();
      const double least = std::max(0.0, mass_min_factor_ * link.mass - kept);
      if (density_max_ > 0 && least > density_max_ * volume)
        throw cfw::InputError(fmt::format(
            "model density: link '{}': its {} ({} voxels of {} m, {:.6g} m^3) cannot hold its minimum mass at "
            "rho_max = {} kg/m^3: {:.6g} kg would need a density of {:.6g} kg/m^3 (raise rho_max, lower "
            "mass_min_factor, or keep more of the link)",
            link.name, regions_[i].origin, grid.centres.size(), h, volume, density_max_, least, least / volume));
      const Index count = first_[i + 1] - first_[i];
      p.upper.segment(first_[i], count).setConstant(density_max_ > 0 ? density_max_ * cell : infinity);
      p.linear.matrix.block(i, first_[i], 1, count).setOnes();
      p.linear.lower[i] = least;
      p.linear.upper[i] = mass_max_factor_ * link.mass - kept;
      p.linear.names.push_back(fmt::format("{} total mass", link.name));
      p.start.segment(first_[i], count).setConstant((1 - keep_) * link.mass / static_cast<double>(count));
    }
    // Built sparse from triplets: 10 entries per voxel column (issue 12's sparse map).
    p.map.resize(n * cfw::kLinkParameters, nx);
    p.map.setFromTriplets(entries.begin(), entries.end());
    return p;
  }

  std::vector<cfw::PointMass> point_masses(const cfw::VectorRef&, Index) const override { return {}; }

  std::optional<cfw::DensityField> density_field(const cfw::VectorRef& x, Index link) const override {
    const cfw::VoxelGrid& grid = grids_.at(static_cast<std::size_t>(link));
    cfw::DensityField field;
    field.voxel_size = grid.size;
    field.centres = grid.centres;
    field.density = x.segment(first_.at(link), first_.at(link + 1) - first_.at(link)) / (grid.size * grid.size * grid.size);
    field.kept_mass = keep_ * original_masses_.at(static_cast<std::size_t>(link));
    field.density_max = density_max_;
    field.region = regions_.at(static_cast<std::size_t>(link)).origin;
    return field;
  }

 private:
  // The link's geometry, or the paper's box centred at L_i's origin (eqs. 11-13).
  cfw::LinkGeometry region(const cfw::Link& link) {
    if (!paper_box_) {
      if (link.geometry.empty())
        throw cfw::InputError(fmt::format(
            "model density: link '{}' has no geometry: give it <collision> (or <visual>) elements in the URDF, a "
            "geometry: list in a YAML robot, or use --model-opt region=paper_box",
            link.name));
      return link.geometry;
    }
    const auto parameters = cfw::link_parameters(link.mass, link.com, link.inertia_com);
    const Vector3 half = cfw::point_set::box_half_sides("density", link, cfw::inertia_about_origin(parameters));
    cfw::Shape box;
    box.kind = cfw::Shape::Kind::box;
    box.size = 2 * half;
    box.source = fmt::format("paper box {:.6g} {:.6g} {:.6g}", box.size.x(), box.size.y(), box.size.z());
    return cfw::LinkGeometry{{box}, "paper box"};
  }

  bool paper_box_;
  double resolution_, density_max_, keep_, mass_min_factor_, mass_max_factor_;
  std::vector<cfw::LinkGeometry> regions_;
  std::vector<cfw::VoxelGrid> grids_;
  std::vector<double> original_masses_;
  std::vector<Index> first_;  // first variable of each link, and the total at the end
};

}  // namespace

CFW_EXPORT_MODEL(DensityModel)
