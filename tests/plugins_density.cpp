// The density model (plugins/models/density): its parametrisation, its optima against the point
// models, and every file a run writes (result.json, the URDF, the .vti fields, the figures).
#include "support.hpp"

#include <cfw/dynamics.hpp>
#include <cfw/error.hpp>
#include <cfw/optimization.hpp>
#include <cfw/registry.hpp>
#include <cfw/robot.hpp>
#include <cfw/trajectory.hpp>

#include <doctest/doctest.h>
#include <fmt/format.h>
#include <mujoco/mujoco.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <numbers>
#include <regex>

using namespace cfw;

namespace {

using Parameters10 = Eigen::Matrix<double, 10, 1>;

// 41 samples of eq. (28): enough for the comparisons, fast.
Trajectory coarse_trajectory() {
  return cycloidal_trajectory(std::vector<CycloidalJoint>(6, {0, std::numbers::pi, 10}), 41);
}

OptimizationResult solve(const std::string& model, const OptionAssignments& options) {
  OptimizationRequest request = test::paper_request(model, "rms", "ipopt");
  request.trajectory = coarse_trajectory();
  request.model_options = options;
  return optimize(PluginRegistry(), request);
}

// The rms objective at its defaults, from direct Newton-Euler: 0.5 sum RMS|f| + 0.5 sum RMS|n|.
double direct_rms_z(const Robot& robot, const Trajectory& trajectory) {
  const RmsTable rms = rms_table(reaction_history(robot, trajectory));
  return 0.5 * rms.force.sum() + 0.5 * rms.moment.sum();
}

// A solid cube's ten parameters, written independently of the plugin: density x volume over its
// eight half-size sub-cubes, recursively, down to point masses (the limit is the cube).
Parameters10 cube_by_subdivision(const Vector3& centre, double edge, double density, int depth) {
  if (depth == 0) return link_parameters(density * edge * edge * edge, centre, Matrix3::Zero());
  Parameters10 sum = Parameters10::Zero();
  for (int corner = 0; corner < 8; ++corner) {
    const Vector3 offset(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
    sum += cube_by_subdivision(centre + 0.25 * edge * offset, edge / 2, density, depth - 1);
  }
  return sum;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  REQUIRE_MESSAGE(in, path.string());
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A .vti as cfw writes it: spacing, the cell counts and the two cell arrays.
struct ImageData {
  double spacing = 0;
  std::array<Index, 3> cells{};
  std::vector<double> density, inside;
};

std::vector<double> numbers_of(const std::string& text) {
  std::vector<double> values;
  std::istringstream in(text);
  for (double v; in >> v;) values.push_back(v);
  return values;
}

ImageData read_vti(const std::filesystem::path& path) {
  const std::string text = read_text(path);
  ImageData image;
  std::smatch m;
  REQUIRE(std::regex_search(text, m, std::regex("WholeExtent=\"0 (\\d+) 0 (\\d+) 0 (\\d+)\"")));
  for (int axis = 0; axis < 3; ++axis) image.cells[axis] = std::stol(m[axis + 1]);
  REQUIRE(std::regex_search(text, m, std::regex("Spacing=\"([^ ]+) ([^ ]+) ([^\"]+)\"")));
  image.spacing = std::stod(m[1]);
  CHECK(std::stod(m[2]) == image.spacing);
  REQUIRE(std::regex_search(text, m, std::regex("Name=\"density\" format=\"ascii\">([^<]*)<")));
  image.density = numbers_of(m[1]);
  REQUIRE(std::regex_search(text, m, std::regex("Name=\"inside\" format=\"ascii\">([^<]*)<")));
  image.inside = numbers_of(m[1]);
  const auto count = static_cast<std::size_t>(image.cells[0] * image.cells[1] * image.cells[2]);
  CHECK(image.density.size() == count);
  CHECK(image.inside.size() == count);
  return image;
}

// The written URDF without its <visual> and <collision> elements (their meshes), for MuJoCo.
std::string without_meshes(std::string text) {
  for (const std::string element : {"visual", "collision"})
    text = std::regex_replace(text, std::regex("<" + element + "[\\s\\S]*?</" + element + ">"), "");
  return text;
}

const std::string kBravoPackage = "example-robot-data=" + test::source_path("tests/data/example-robot-data");

}  // namespace

TEST_CASE("density: each voxel is a solid cube, phi is linear in the densities, the start holds the original mass") {
  const Robot robot = default_robot();
  const auto model = PluginRegistry().create_model("density", {{"region", "paper_box"}, {"resolution", "0.1"}});
  const Parametrisation p = model->parametrise(robot);
  REQUIRE(p.variable_count() > 6);
  CHECK((p.lower.array() == 0).all());
  CHECK((p.upper.array() == std::numeric_limits<double>::infinity()).all());
  const Vector start_parameters = p.map * p.start + p.offset;
  for (Index i = 0; i < robot.joint_count(); ++i) {
    INFO("link " << i + 1);
    const std::optional<DensityField> field = model->density_field(p.start, i);
    REQUIRE(field);
    CHECK(field->voxel_size == 0.1);
    CHECK(field->region == "paper box");
    // A uniform density holding the link's mass.
    CHECK(field->field_mass() == doctest::Approx(robot.links[i].mass).epsilon(1e-12));
    CHECK(start_parameters[i * kLinkParameters] == doctest::Approx(robot.links[i].mass).epsilon(1e-12));
    CHECK((field->density.array() == field->density[0]).all());
    CHECK(field->filled_share() == 1.0);
    // Each column: a unit-density solid cube at its voxel centre, on its own link's rows only.
    Index first = 0;
    for (Index k = 0; k < i; ++k) first += model->density_field(p.start, k)->voxel_count();
    for (Index v = 0; v < field->voxel_count(); v += std::max<Index>(1, field->voxel_count() / 7)) {
      // 32^3 point masses miss 1/32^2 of the cube's own moments (h^2/12 per axis): ~1e-6 here.
      const Parameters10 expected = cube_by_subdivision(field->centres[v], 0.1, 1.0, 5) / (0.1 * 0.1 * 0.1);
      const Vector column = p.map.col(first + v);
      CHECK(test::relative_difference(column.segment<10>(i * kLinkParameters), expected) < 1e-4);
      CHECK(column.norm() == doctest::Approx(column.segment<10>(i * kLinkParameters).norm()).epsilon(1e-15));
    }
  }
}

TEST_CASE("density: the start is a uniform density, and the report says how far it is from the original") {
  const OptimizationResult r = solve("density", {{"region", "paper_box"}, {"resolution", "0.25"}});
  REQUIRE(r.summary.status == SolverStatus::converged);
  CHECK_FALSE(r.start.original_in_design_space);
  CHECK(r.start.model_start);
  CHECK_FALSE(r.start.model_start_is_original);
  REQUIRE(r.start.com_offset.size() == 6);
  for (Index i = 0; i < 6; ++i) {
    // The box is centred at O_{i+1}: the uniform start's COM is the box centre, the origin.
    CHECK(r.start.com_offset[i] == doctest::Approx(default_robot().links[i].com.norm()).epsilon(1e-9));
    CHECK(r.start.inertia_difference[i] > 0);
  }
  // The original z is the robot's own, not the start's.
  CHECK(r.original_objective == doctest::Approx(direct_rms_z(default_robot(), coarse_trajectory())).epsilon(1e-9));
  CHECK(r.start.objective != doctest::Approx(r.original_objective).epsilon(1e-3));
}

TEST_CASE("density: on the paper's box the optimum is within the discretisation bound of the non-negative eightpoint optimum") {
  // The bound: eightpoint's optimal vertex masses, each moved into the voxel nearest its vertex
  // (a solid cube there), is a design of the density model; its z, by direct Newton-Euler, less
  // eightpoint's z is the discretisation's cost (docs/density.md).
  const double resolution = 0.15;
  const OptimizationResult eight = solve("eightpoint", {{"nonnegative", "true"}});
  const auto model = PluginRegistry().create_model("density", {{"region", "paper_box"}, {"resolution", fmt::format("{}", resolution)}});
  const Robot robot = default_robot();
  const Parametrisation p = model->parametrise(robot);
  Vector snapped = Vector::Zero(robot.joint_count() * kLinkParameters);
  for (Index i = 0; i < robot.joint_count(); ++i) {
    const DensityField field = *model->density_field(p.start, i);
    for (const PointMass& vertex : eight.links[i].point_masses) {
      Index nearest = 0;
      for (Index v = 0; v < field.voxel_count(); ++v)
        if ((field.centres[v] - vertex.position).norm() < (field.centres[nearest] - vertex.position).norm()) nearest = v;
      const double h = field.voxel_size;
      snapped.segment<10>(i * kLinkParameters) +=
          link_parameters(vertex.mass, field.centres[nearest], Matrix3::Identity() * vertex.mass * h * h / 6);
    }
  }
  const Trajectory trajectory = coarse_trajectory();
  const double bound = direct_rms_z(robot.with_inertial_parameters(snapped), trajectory);
  const OptimizationResult density = solve("density", {{"region", "paper_box"}, {"resolution", fmt::format("{}", resolution)}});
  REQUIRE(density.summary.status == SolverStatus::converged);
  MESSAGE("eightpoint z " << eight.optimized_objective << ", snapped " << bound << ", density " << density.optimized_objective
                          << " (" << density.variable_count << " variables)");
  CHECK(density.optimized_objective <= bound * (1 + 1e-7));
  // The bound itself is close: the voxels reach within h sqrt(3)/2 of each vertex.
  CHECK(bound - eight.optimized_objective < 0.05 * eight.optimized_objective);
  // Direct Newton-Euler on the reported design gives the reported z.
  CHECK(direct_rms_z(density.optimized_robot, trajectory) ==
        doctest::Approx(density.optimized_objective).epsilon(1e-9));
}

TEST_CASE("density: with a finite rho_max, z rises monotonically as rho_max falls") {
  // At 0.25 m the optimum's densest voxel holds about 500 kg/m^3 and the least density that holds
  // every link's mass is 72 kg/m^3 (link2: 15.8 kg in 14 voxels): bounds from none down towards it.
  double previous = 0, unbounded = 0;
  for (const std::string rho_max : {"0", "400", "200", "100"}) {
    INFO("rho_max " << rho_max);
    const OptimizationResult r = solve("density", {{"region", "paper_box"}, {"resolution", "0.25"}, {"rho_max", rho_max}});
    REQUIRE(r.summary.status == SolverStatus::converged);
    MESSAGE("rho_max " << rho_max << ": z " << r.optimized_objective);
    CHECK(r.optimized_objective >= previous * (1 - 1e-7));
    previous = r.optimized_objective;
    if (unbounded == 0) unbounded = previous;
    for (const LinkDesign& link : r.links) {
      REQUIRE(link.density);
      if (rho_max != "0") CHECK(link.density->density.maxCoeff() <= std::stod(rho_max) * (1 + 1e-7));
      CHECK(link.realizability.realizable());
      CHECK_FALSE(link.realizability.degenerate());
    }
  }
  CHECK(previous > 1.01 * unbounded);  // the bounds bite
}

TEST_CASE("density: keep holds a share of each link as given and places the rest") {
  const Robot robot = default_robot();
  const auto model = PluginRegistry().create_model("density", {{"region", "paper_box"}, {"resolution", "0.15"}, {"keep", "0.25"}});
  const Parametrisation p = model->parametrise(robot);
  CHECK(test::relative_difference(p.offset, 0.25 * robot.inertial_parameters()) < 1e-15);
  for (Index i = 0; i < robot.joint_count(); ++i) {
    const DensityField field = *model->density_field(p.start, i);
    CHECK(field.kept_mass == doctest::Approx(0.25 * robot.links[i].mass).epsilon(1e-15));
    CHECK(field.field_mass() == doctest::Approx(0.75 * robot.links[i].mass).epsilon(1e-12));
    // Total mass within [1, 5] x m: the row on the voxels' share.
    CHECK(p.linear.lower[i] == doctest::Approx(0.75 * robot.links[i].mass).epsilon(1e-15));
    CHECK(p.linear.upper[i] == doctest::Approx(4.75 * robot.links[i].mass).epsilon(1e-15));
  }
}

TEST_CASE("density: bad options and regions are refused naming the link, the option and what is needed") {
  const Robot robot = default_robot();
  const auto refuse = [&](const OptionAssignments& options, const std::string& message) {
    CHECK_THROWS_WITH_AS(PluginRegistry().create_model("density", options)->parametrise(robot),
                         doctest::Contains(message.c_str()), InputError);
  };
  refuse({{"region", "paper_box"}, {"resolution", "0.1"}, {"rho_max", "10"}},
         "model density: link 'link1': its paper box");
  refuse({{"region", "paper_box"}, {"resolution", "0.1"}, {"rho_max", "10"}}, "would need a density of");
  refuse({}, "model density: link 'link1' has no geometry: give it <collision> (or <visual>) elements in the URDF, a "
             "geometry: list in a YAML robot, or use --model-opt region=paper_box");
  refuse({{"region", "paper_box"}, {"resolution", "1e-5"}}, "voxels of 1e-05 m");
  for (const auto& [key, value] : std::vector<std::pair<std::string, std::string>>{
           {"resolution", "0"}, {"resolution", "-1"}, {"rho_max", "-1"}, {"keep", "1.5"}, {"keep", "-0.1"}})
    CHECK_THROWS_WITH_AS(PluginRegistry().create_model("density", {{key, value}}),
                         doctest::Contains(("option " + key).c_str()), OptionError);
}

TEST_CASE("density: a run on a real arm writes the fields, figures and URDF, read back by cfw analyze and MuJoCo") {
  const auto dir = test::fresh_directory("density_run");
  const std::string robot = test::source_path("tests/data/example-robot-data/bravo7_no_ee.urdf");
  // The command: --plot alone writes the fields (figs/LINK.vti) beside the figures.
  const std::string command = "run --robot '" + robot + "' --package-path '" + kBravoPackage +
                              "' --model density --model-opt resolution=0.05 --objective rms --solver ipopt --plot-format png --quiet";
  const test::CommandResult run = test::run_cli(command + " --urdf-out '" + (dir / "d.urdf").string() + "' --output '" +
                                                (dir / "result.json").string() + "' --plot '" + (dir / "figs").string() + "'");
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  CHECK(run.output.find("Density field per link") != std::string::npos);
  const nlohmann::json result = test::read_json(dir / "result.json");
  CHECK(result["solver"]["status"] == "converged");
  const Robot written = load_robot((dir / "d.urdf").string());
  const Robot given = load_robot(robot);
  REQUIRE(written.joint_count() == given.joint_count());
  // result.json per link against the .vti: voxel size and count, field and kept mass, link mass.
  for (Index i = 0; i < written.joint_count(); ++i) {
    const nlohmann::json& link = result["optimized"]["links"][i];
    INFO(link["name"]);
    const ImageData image = read_vti(dir / "figs" / (given.links[i].name + ".vti"));
    const double h = link["density"]["voxel_size"].get<double>();
    CHECK(image.spacing == h);
    CHECK(std::count(image.inside.begin(), image.inside.end(), 1.0) == link["density"]["voxel_count"].get<Index>());
    double field = 0;
    for (double rho : image.density) field += rho * h * h * h;
    CHECK(field == doctest::Approx(link["density"]["field_mass"].get<double>()).epsilon(1e-12));
    CHECK(field + link["density"]["kept_mass"].get<double>() == doctest::Approx(link["mass"].get<double>()).epsilon(1e-9));
    CHECK(written.links[i].mass == doctest::Approx(link["mass"].get<double>()).epsilon(1e-12));
    CHECK(link["realizable"].get<bool>());
    CHECK_FALSE(link["degenerate"].get<bool>());
    // The figure: a PNG.
    const std::string png = read_text(dir / "figs" / ("density_" + given.links[i].name + ".png"));
    CHECK(png.substr(1, 3) == "PNG");
  }
  // cfw analyze reads the design back with the reactions the run reported.
  const test::CommandResult analyze = test::run_cli("analyze --robot '" + (dir / "d.urdf").string() + "' --package-path '" +
                                                    kBravoPackage + "' --output '" + (dir / "analysis.json").string() + "'");
  INFO(analyze.output);
  REQUIRE(analyze.exit_code == 0);
  const nlohmann::json analysis = test::read_json(dir / "analysis.json");
  for (Index j = 0; j < written.joint_count(); ++j) {
    CHECK(analysis["rms"]["force"][j].get<double>() ==
          doctest::Approx(result["optimized"]["rms"]["force"][j].get<double>()).epsilon(1e-12));
    CHECK(analysis["rms"]["moment"][j].get<double>() ==
          doctest::Approx(result["optimized"]["rms"]["moment"][j].get<double>()).epsilon(1e-12));
  }
  // MuJoCo's compiler accepts the written inertials (meshes stripped).
  test::write_file(dir / "bare.urdf", without_meshes(read_text(dir / "d.urdf")));
  char error[1000] = "";
  mjModel* model = mj_loadXML((dir / "bare.urdf").string().c_str(), nullptr, error, sizeof error);
  INFO(error);
  CHECK(model != nullptr);
  if (model) mj_deleteModel(model);

  // --density-out DIR takes the fields there, the figures staying in the --plot directory.
  const auto other = test::fresh_directory("density_run_fields");
  const test::CommandResult elsewhere = test::run_cli(command + " --density-out '" + (other / "fields").string() +
                                                      "' --plot '" + (other / "figs").string() + "'");
  INFO(elsewhere.output);
  REQUIRE(elsewhere.exit_code == 0);
  for (Index i = 0; i < given.joint_count(); ++i) {
    const std::string& name = given.links[i].name;
    CHECK(std::filesystem::exists(other / "fields" / (name + ".vti")));
    CHECK_FALSE(std::filesystem::exists(other / "figs" / (name + ".vti")));
    CHECK(std::filesystem::exists(other / "figs" / ("density_" + name + ".png")));
  }
  std::filesystem::remove_all(other);
}

TEST_CASE("density: the UR5's link cylinders (data/robots/ur5.yaml geometry:) hold its stated inertias, and its density design is certified and read back") {
  const std::string robot = test::source_path("data/robots/ur5.yaml");
  // Each cylinder is centred on the published COM with ur_description's radius and length, which
  // give the file's inertia: so it fits (the grid reproduces it with non-negative masses).
  const test::CommandResult original = test::run_cli("analyze --robot '" + robot + "'");
  INFO(original.output);
  REQUIRE(original.exit_code == 0);
  for (const char* link : {"shoulder", "upper_arm", "forearm", "wrist_1", "wrist_2", "wrist_3"})
    CHECK(original.output.find(std::string("  ") + link + ": 1 shape (geometry:)") != std::string::npos);
  CHECK(original.output.find("inertia fits") != std::string::npos);
  CHECK(original.output.find("cannot fit") == std::string::npos);
  CHECK(original.output.find("undecided") == std::string::npos);

  const auto dir = test::fresh_directory("density_ur5");
  const test::CommandResult run = test::run_cli("run --robot '" + robot +
                                                "' --model density --model-opt resolution=0.03 --objective rms --solver ipopt "
                                                "--urdf-out '" + (dir / "d.urdf").string() + "' --output '" +
                                                (dir / "result.json").string() + "' --quiet");
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  const nlohmann::json result = test::read_json(dir / "result.json");
  CHECK(result["solver"]["status"] == "converged");
  CHECK(result["certificate"]["certified"].get<bool>());
  CHECK(result["certificate"]["gap"].get<double>() <= kCertifiedGap);
  const test::CommandResult analyze =
      test::run_cli("analyze --robot '" + (dir / "d.urdf").string() + "' --output '" + (dir / "analysis.json").string() + "'");
  INFO(analyze.output);
  REQUIRE(analyze.exit_code == 0);
  const nlohmann::json analysis = test::read_json(dir / "analysis.json");
  for (Index j = 0; j < 6; ++j) {
    CHECK(analysis["rms"]["force"][j].get<double>() ==
          doctest::Approx(result["optimized"]["rms"]["force"][j].get<double>()).epsilon(1e-12));
    CHECK(analysis["rms"]["moment"][j].get<double>() ==
          doctest::Approx(result["optimized"]["rms"]["moment"][j].get<double>()).epsilon(1e-12));
  }
  char error[1000] = "";
  mjModel* model = mj_loadXML((dir / "d.urdf").string().c_str(), nullptr, error, sizeof error);
  INFO(error);
  CHECK(model != nullptr);
  if (model) mj_deleteModel(model);
}
