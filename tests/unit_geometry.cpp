// Link geometry (issue 13): inside tests, voxels, mesh files and URIs, URDF and YAML geometry, and
// whether a stated inertia fits inside a link.
#include "support.hpp"

#include <cfw/error.hpp>
#include <cfw/geometry.hpp>
#include <cfw/robot.hpp>
#include <cfw/urdf.hpp>

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <random>

using namespace cfw;
namespace fs = std::filesystem;

namespace {

const std::string kMeshes = test::source_path("tests/data/geometry");

Shape primitive(Shape::Kind kind, const Vector3& size, const Placement& placement = {}) {
  Shape shape;
  shape.kind = kind;
  shape.size = size;
  shape.placement = placement;
  return shape;
}
LinkGeometry geometry_of(std::vector<Shape> shapes) {
  LinkGeometry geometry;
  geometry.shapes = std::move(shapes);
  return geometry;
}
Placement turned(double angle, const Vector3& axis, const Vector3& translation) {
  return {Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix(), translation};
}
// Relative agreement (doctest's Approx adds 1 to the scale, which makes small volumes agree with anything).
bool close(double value, double expected, double tolerance) { return std::abs(value - expected) <= tolerance * std::abs(expected); }

Shape mesh(const std::string& name, const Vector3& scale = Vector3::Ones()) {
  return read_mesh(kMeshes + "/" + name, scale, "test");
}

// Sets an environment variable for one scope.
struct ScopedEnvironment {
  std::string name;
  ScopedEnvironment(const std::string& variable, const std::string& value) : name(variable) {
    ::setenv(name.c_str(), value.c_str(), 1);
  }
  ~ScopedEnvironment() { ::unsetenv(name.c_str()); }
};

}  // namespace

TEST_CASE("geometry: primitives contain what they should, and their bounds hold them") {
  const Placement placement = turned(0.7, Vector3(1, 2, 3), Vector3(0.1, -0.2, 0.3));
  const Shape box = primitive(Shape::Kind::box, Vector3(0.1, 0.2, 0.3), placement);
  const Shape cylinder = primitive(Shape::Kind::cylinder, Vector3(0.05, 0.05, 0.4), placement);
  const Shape sphere = primitive(Shape::Kind::sphere, Vector3::Constant(0.08), placement);
  CHECK(box.contains(placement * Vector3(0.049, -0.099, 0.149)));
  CHECK_FALSE(box.contains(placement * Vector3(0.051, 0, 0)));
  CHECK(cylinder.contains(placement * Vector3(0.035, 0.035, -0.199)));
  CHECK_FALSE(cylinder.contains(placement * Vector3(0.036, 0.036, 0)));
  CHECK_FALSE(cylinder.contains(placement * Vector3(0, 0, 0.201)));
  CHECK(sphere.contains(placement * Vector3(0.0799, 0, 0)));
  CHECK_FALSE(sphere.contains(placement * Vector3(0.0566, 0.0566, 0)));
  CHECK(close(box.volume(), 0.006, 1e-14));
  CHECK(close(cylinder.volume(), std::numbers::pi * 0.05 * 0.05 * 0.4, 1e-14));
  // Bounds: every point inside lies within them, and they are tight for the cylinder.
  std::mt19937 random(5);
  std::uniform_real_distribution<double> coordinate(-0.5, 0.5);
  for (const Shape* shape : {&box, &cylinder, &sphere}) {
    const Eigen::AlignedBox3d bounds = shape->bounds();
    for (int k = 0; k < 20000; ++k) {
      const Vector3 p(coordinate(random), coordinate(random), coordinate(random));
      if (shape->contains(p)) REQUIRE(bounds.contains(p));
    }
  }
  const Shape upright = primitive(Shape::Kind::cylinder, Vector3(0.05, 0.05, 0.4), turned(std::numbers::pi / 2, Vector3::UnitX(), Vector3::Zero()));
  CHECK(upright.bounds().sizes().isApprox(Vector3(0.1, 0.4, 0.1), 1e-12));
}

TEST_CASE("geometry: the voxel volume of a sphere and of a cylinder converges to the exact one") {
  const double r = 0.1, cylinder_r = 0.05, length = 0.3;
  const LinkGeometry sphere = geometry_of({primitive(Shape::Kind::sphere, Vector3::Constant(r))});
  const LinkGeometry cylinder = geometry_of({primitive(Shape::Kind::cylinder, Vector3(cylinder_r, cylinder_r, length),
                                                       turned(0.4, Vector3(1, 1, 0), Vector3(0.2, 0, 0)))});
  const std::vector<std::pair<const LinkGeometry*, double>> cases = {
      {&sphere, 4 * std::numbers::pi * r * r},
      {&cylinder, 2 * std::numbers::pi * cylinder_r * (cylinder_r + length)}};
  for (const auto& [geometry, area] : cases) {
    const double exact = geometry->shapes[0].volume();
    double error = 0;
    for (const double resolution : {0.02, 0.01, 0.005, 0.0025}) {
      const VoxelGrid grid = voxelize(*geometry, resolution, "test");
      error = std::abs(grid.volume() - exact);
      INFO("resolution ", resolution, ": ", grid.centres.size(), " cells, relative error ", error / exact);
      // Only cells cut by the surface can be wrong: those within half a cell diagonal of it.
      CHECK(error <= area * resolution * std::sqrt(3.0) / 2);
      for (const Vector3& centre : grid.centres) REQUIRE(geometry->contains(centre));
    }
    CHECK(error / exact < 0.002);
  }
}

TEST_CASE("geometry: closed STL and OBJ meshes are read, welded, closed, with their exact volume") {
  const Shape cube = mesh("cube.stl");
  CHECK(cube.closed);
  CHECK(cube.vertices.size() == 8);
  CHECK(cube.triangles.size() == 12);
  CHECK(close(cube.volume(), 1e-3, 1e-6));  // assimp reads single precision
  const Shape tetra = mesh("tetra.obj");
  CHECK(tetra.closed);
  CHECK(close(tetra.volume(), 1e-3 / 6, 1e-6));
  const Shape scaled = mesh("cube.stl", Vector3(2, 1, 3));
  CHECK(close(scaled.volume(), 6e-3, 1e-6));
  CHECK(scaled.bounds().sizes().isApprox(Vector3(0.2, 0.1, 0.3), 1e-6));
}

TEST_CASE("geometry: a closed mesh's inside test agrees with the primitive it triangulates, on edges too") {
  // Grids whose centres fall on the cube's face diagonals and vertices' columns: each such point is
  // given to exactly one triangle, so the mesh and the box give the same cells.
  const Placement placement = turned(0.3, Vector3(0, 0, 1), Vector3(0.01, 0.02, 0));
  Shape cube = mesh("cube.stl");
  for (const Placement& where : {Placement{}, placement}) {
    cube.placement = where;
    const LinkGeometry as_mesh = geometry_of({cube});
    const LinkGeometry as_box = geometry_of({primitive(Shape::Kind::box, Vector3::Constant(0.1), where)});
    // Symmetric grids (no centre on a face): odd counts put a column through the faces' centres,
    // where both diagonals cross; every count puts columns along the diagonals x = y and x = -y.
    for (const double resolution : {0.0115, 0.0105, 0.0145, 0.013}) {
      INFO("resolution ", resolution);
      CHECK(voxelize(as_mesh, resolution, "mesh").centres.size() == voxelize(as_box, resolution, "box").centres.size());
    }
  }
  cube.placement = placement;
  const Shape box = primitive(Shape::Kind::box, Vector3::Constant(0.1), placement);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> coordinate(-0.08, 0.08);
  for (int k = 0; k < 5000; ++k) {
    const Vector3 p(coordinate(random), coordinate(random), coordinate(random));
    REQUIRE(cube.contains(p) == box.contains(p));
  }
  CHECK(cube.contains(placement * Vector3::Zero()));  // on the columns of two diagonals and the centre
  const VoxelGrid tetra = voxelize(geometry_of({mesh("tetra.obj")}), 0.00093, "tetra");
  CHECK(close(tetra.volume(), 1e-3 / 6, 0.03));
}

TEST_CASE("geometry: an open mesh is flagged and falls back to the generalized winding number") {
  const Shape open = mesh("open_cube.stl");
  CHECK_FALSE(open.closed);
  CHECK(std::isnan(open.volume()));
  CHECK(open.contains(Vector3(0, 0, 0)));        // winding number 5/6 at the centre
  CHECK(open.contains(Vector3(0, 0, -0.04)));
  CHECK_FALSE(open.contains(Vector3(0, 0, 0.2)));
  CHECK_FALSE(open.contains(Vector3(0.06, 0, 0)));
  CHECK(open.describe().find("open") != std::string::npos);
  const VoxelGrid grid = voxelize(geometry_of({open}), 0.01, "open");
  // The lid's hole is filled smoothly: nearly all of the cube's 1000 cells.
  CHECK(grid.centres.size() > 900);
  CHECK(grid.centres.size() <= 1000);
}

TEST_CASE("geometry: unreadable, empty and zero-volume meshes are refused, naming what and the file") {
  CHECK_THROWS_WITH_AS(read_mesh(kMeshes + "/not_a_mesh.stl", Vector3::Ones(), "link 'a'"),
                       doctest::Contains(("link 'a': mesh '" + kMeshes + "/not_a_mesh.stl' cannot be read").c_str()), InputError);
  CHECK_THROWS_AS(read_mesh(kMeshes + "/empty.stl", Vector3::Ones(), "link 'a'"), InputError);
  CHECK_THROWS_WITH_AS(read_mesh(kMeshes + "/flat.obj", Vector3::Ones(), "link 'a'"),
                       doctest::Contains("flat.obj' encloses zero volume"), InputError);
}

TEST_CASE("geometry: mesh URIs resolve through --package-path, CFW_PACKAGE_PATH, the robot's folder and file://") {
  const std::string data = test::source_path("tests/data");
  GeometryOptions options;
  CHECK(resolve_mesh_uri("cube.stl", kMeshes, options, "x") == kMeshes + "/cube.stl");
  CHECK(resolve_mesh_uri("file://" + kMeshes + "/cube.stl", "/elsewhere", options, "x") == kMeshes + "/cube.stl");
  // Inside a folder named like the package, the package is that folder.
  const std::string bravo_meshes = data + "/example-robot-data/robots/bravo7_description/meshes";
  CHECK(fs::equivalent(resolve_mesh_uri("package://example-robot-data/robots/bravo7_description/meshes/RS2-161_convex_hull.stl",
                                        data + "/example-robot-data", options, "x"),
                       bravo_meshes + "/RS2-161_convex_hull.stl"));
  CHECK_THROWS_WITH_AS(resolve_mesh_uri("package://parts/cube.stl", "/nowhere", options, "robot.urdf:3: link 'a'"),
                       "robot.urdf:3: link 'a': mesh 'package://parts/cube.stl' not found; tried: nowhere (give "
                       "--package-path parts=DIR or set CFW_PACKAGE_PATH)",
                       InputError);
  options.package_paths = {{"parts", "/first"}, {"parts", kMeshes}};
  CHECK(resolve_mesh_uri("package://parts/cube.stl", "/nowhere", options, "x") == kMeshes + "/cube.stl");
  options.package_paths = {{"parts", "/first"}};
  {
    const ScopedEnvironment path("CFW_PACKAGE_PATH", "/second:" + data);
    CHECK(resolve_mesh_uri("package://geometry/tetra.obj", "/nowhere", options, "x") == data + "/geometry/tetra.obj");
    CHECK_THROWS_WITH_AS(resolve_mesh_uri("package://parts/cube.stl", "/nowhere", options, "x"),
                         ("x: mesh 'package://parts/cube.stl' not found; tried: /first/cube.stl, /second/parts/cube.stl, " +
                          data + "/parts/cube.stl (give --package-path parts=DIR or set CFW_PACKAGE_PATH)").c_str(),
                         InputError);
  }
  CHECK_THROWS_WITH_AS(resolve_mesh_uri("http://example.org/a.stl", "/", options, "x"),
                       "x: mesh URI 'http://example.org/a.stl': cfw reads package://, file:// and plain paths", InputError);
}

namespace {

std::string arm_urdf(const std::string& collision, const std::string& extra = "") {
  return R"(<robot name="arm">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="upper">
    <inertial><mass value="2"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" iyz="0" ixz="0"/></inertial>
)" + collision + R"(
  </link>
  <joint name="fixed" type="fixed"><parent link="upper"/><child link="tool"/><origin xyz="0 0 0.5" rpy="0 0 1.5707963267948966"/></joint>
  <link name="tool">
    <inertial><mass value="1"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" iyz="0" ixz="0"/></inertial>
    <collision><origin xyz="0.1 0 0"/><geometry><box size="0.2 0.1 0.05"/></geometry></collision>
  </link>
)" + extra + "</robot>\n";
}

const std::string kShapes = R"(    <collision><origin xyz="0 0 0.25"/><geometry><cylinder radius="0.05" length="0.5"/></geometry></collision>
    <collision><geometry><sphere radius="0.08"/></geometry></collision>
    <collision><origin xyz="0 0 -0.1" rpy="0 0 0.5"/><geometry><mesh filename="cube.stl" scale="1 2 1"/></geometry></collision>
    <visual><geometry><box size="0.3 0.3 0.3"/></geometry></visual>)";

GeometryOptions elements(GeometryOptions::Elements which) {
  GeometryOptions options;
  options.elements = which;
  return options;
}

}  // namespace

TEST_CASE("geometry: URDF collision or visual elements, with origin and scale, and fixed links' geometry merged") {
  const std::string source = kMeshes + "/arm.urdf";  // meshes relative to the URDF's folder
  const Robot robot = parse_urdf(arm_urdf(kShapes), source, {}, Vector3(0, 0, -9.81), elements(GeometryOptions::Elements::collision));
  REQUIRE(robot.links.size() == 1);
  const LinkGeometry& geometry = robot.links[0].geometry;
  CHECK(geometry.origin == "collision");
  REQUIRE(geometry.shapes.size() == 4);
  CHECK(geometry.shapes[0].kind == Shape::Kind::cylinder);
  CHECK(geometry.shapes[0].placement.translation.isApprox(Vector3(0, 0, 0.25)));
  CHECK(geometry.shapes[2].kind == Shape::Kind::mesh);
  CHECK(geometry.shapes[2].source == "cube.stl");
  CHECK(close(geometry.shapes[2].volume(), 2e-3, 1e-6));
  CHECK(geometry.contains(Vector3(0, 0, -0.1) + Eigen::AngleAxisd(0.5, Vector3::UnitZ()) * Vector3(0.04, 0.09, 0)));
  // The tool's box, fixed 0.5 m up and turned 90 degrees: its 0.2 m side now runs along y.
  CHECK(geometry.shapes[3].kind == Shape::Kind::box);
  CHECK(geometry.contains(Vector3(0, 0.19, 0.5)));
  CHECK_FALSE(geometry.contains(Vector3(0.19, 0, 0.5)));
  const Robot visual = parse_urdf(arm_urdf(kShapes), source, {}, Vector3(0, 0, -9.81), elements(GeometryOptions::Elements::visual));
  REQUIRE(visual.links[0].geometry.shapes.size() == 1);
  CHECK(visual.links[0].geometry.origin == "visual");
  CHECK(visual.links[0].geometry.shapes[0].size == Vector3::Constant(0.3));
  CHECK(parse_urdf(arm_urdf(kShapes), source).links[0].geometry.empty());  // the kernel's default reads none
}

TEST_CASE("geometry: a URDF's missing mesh names the file, line, link, URI and every place tried") {
  const std::string missing = R"(    <collision><geometry><mesh filename="package://parts/arm.stl"/></geometry></collision>)";
  GeometryOptions options = elements(GeometryOptions::Elements::collision);
  options.package_paths = {{"parts", "/opt/parts"}};
  CHECK_THROWS_WITH_AS(parse_urdf(arm_urdf(missing), "/robots/arm.urdf", {}, Vector3(0, 0, -9.81), options),
                       "/robots/arm.urdf:5: link 'upper': mesh 'package://parts/arm.stl' not found; tried: "
                       "/opt/parts/arm.stl (give --package-path parts=DIR or set CFW_PACKAGE_PATH)",
                       InputError);
  const std::string open = R"(    <collision><geometry><mesh filename="open_cube.stl"/></geometry></collision>)";
  const Robot robot = parse_urdf(arm_urdf(open), kMeshes + "/arm.urdf", {}, Vector3(0, 0, -9.81), options);
  REQUIRE(robot.warnings.size() == 1);
  CHECK(robot.warnings[0].find("link 'upper': mesh 'open_cube.stl' is not closed") != std::string::npos);
}

TEST_CASE("geometry: the Bravo 7's collision meshes (real STL files) are closed and voxelize to their volume") {
  const Robot bravo = load_robot(test::source_path("tests/data/example-robot-data/bravo7_no_ee.urdf"), {},
                                 elements(GeometryOptions::Elements::collision));
  for (const Link& link : bravo.links) {
    INFO(link.name);
    REQUIRE_FALSE(link.geometry.empty());
    for (const Shape& shape : link.geometry.shapes)
      if (shape.kind == Shape::Kind::mesh) CHECK(shape.closed);
  }
  // One convex hull alone: its voxels at 2 mm hold its exact volume to a few per cent.
  const Shape& hull = bravo.links[0].geometry.shapes[0];
  REQUIRE(hull.kind == Shape::Kind::mesh);
  const VoxelGrid grid = voxelize(geometry_of({hull}), 0.002, "hull");
  INFO(hull.source, ": voxels ", grid.volume(), " m^3, exact ", hull.volume(), " m^3");
  CHECK(close(grid.volume(), hull.volume(), 0.05));
}

TEST_CASE("geometry: a Jaco COLLADA mesh (real DAE file) is read in metres, Z up as in ROS") {
  const Shape ring = read_mesh(test::source_path("tests/data/example-robot-data/robots/kinova_description/meshes/ring_small.dae"),
                               Vector3::Ones(), "ring");
  CHECK(ring.triangles.size() > 100);
  const Vector3 size = ring.bounds().sizes();
  INFO(size.transpose());
  CHECK(size.maxCoeff() < 0.2);   // a ring a few centimetres across, not centimetres read as metres
  CHECK(size.maxCoeff() > 0.02);
}

TEST_CASE("geometry: a native YAML robot's geometry: list, and its errors") {
  const std::string robot_text = R"(name: one
links:
  - name: a
    a: 0
    b: 0
    alpha: 0
    mass: 1
    com: [0, 0, 0]
    inertia: {xx: 0.01, yy: 0.01, zz: 0.01}
    geometry:
      - box: [0.1, 0.2, 0.3]
        xyz: [0, 0, 0.1]
        rpy: [0, 0, 90]
      - cylinder: {radius: 0.05, length: 0.4}
      - sphere: 0.1
      - mesh: tetra.obj
        scale: [2, 2, 2]
)";
  const Robot robot = parse_robot(robot_text, kMeshes + "/one.yaml");
  const LinkGeometry& geometry = robot.links[0].geometry;
  REQUIRE(geometry.shapes.size() == 4);
  CHECK(geometry.origin == "geometry:");
  CHECK(geometry.shapes[0].bounds().sizes().isApprox(Vector3(0.2, 0.1, 0.3), 1e-12));  // turned by 90 degrees
  CHECK(close(geometry.shapes[3].volume(), 8e-3 / 6, 1e-6));
  const auto with = [&](const std::string& shapes) {
    return robot_text.substr(0, robot_text.find("      - box")) + shapes;
  };
  CHECK_THROWS_WITH_AS(parse_robot(with("      - {box: [1, 1, 1], sphere: 1}\n"), "r.yaml"),
                       "r.yaml:11: links[0].geometry[0]: expected exactly one of box, cylinder, sphere, mesh, got box, sphere",
                       InputError);
  CHECK_THROWS_WITH_AS(parse_robot(with("      - {sphere: -1}\n"), "r.yaml"),
                       "r.yaml:11: links[0].geometry[0].sphere: sizes must be positive", InputError);
  CHECK_THROWS_WITH_AS(parse_robot(with("      - {mesh: none.stl}\n"), "/robots/r.yaml"),
                       "/robots/r.yaml:11: links[0].geometry[0].mesh: mesh 'none.stl' not found; tried: /robots/none.stl",
                       InputError);
}

TEST_CASE("geometry: voxelize refuses a bad resolution and, estimated first, a grid above the memory limit") {
  const LinkGeometry box = geometry_of({primitive(Shape::Kind::box, Vector3::Constant(1))});
  CHECK_THROWS_WITH_AS(voxelize(box, 0, "link 'a'"), "link 'a': voxel resolution must be a positive number of metres, got 0",
                       InputError);
  CHECK_THROWS_WITH_AS(voxelize(LinkGeometry{}, 0.01, "link 'a'"), doctest::Contains("link 'a': has no geometry"), InputError);
  const ScopedEnvironment limit("CFW_MEMORY_LIMIT", "64M");
  CHECK_THROWS_WITH_AS(voxelize(box, 0.001, "link 'a'"),
                       doctest::Contains("link 'a': voxels of 0.001 m (1e+09 cells in the 1 x 1 x 1 m bounding box) would "
                                         "need about 23.3 GiB of memory, more than the limit of 0.1 GiB"),
                       InputError);
  CHECK(voxelize(box, 0.05, "link 'a'").centres.size() == 8000);
}

TEST_CASE("geometry: a solid cube's inertia fits its box, a point mass outside the bounding ellipsoid cannot") {
  const LinkGeometry box = geometry_of({primitive(Shape::Kind::box, Vector3(0.1, 0.2, 0.3), turned(0.3, Vector3(1, 0, 1), Vector3(0.05, 0, 0.1)))});
  const Placement frame = box.shapes[0].placement;
  // A solid box of 2 kg filling the geometry (inertia about its centre, in L_i axes).
  const double m = 2;
  const Vector3 e = box.shapes[0].size;
  const Matrix3 own = (m / 12 * Vector3(e.y() * e.y() + e.z() * e.z(), e.x() * e.x() + e.z() * e.z(),
                                        e.x() * e.x() + e.y() * e.y())).asDiagonal();
  const InertiaFit solid = check_inertia_fit(box, link_parameters(m, frame.translation, frame.rotation * own * frame.rotation.transpose()));
  INFO("residual ", solid.residual, ", margin ", solid.ellipsoid_margin, ", ", solid.grid_points, " points");
  CHECK(solid.verdict == InertiaFit::Verdict::fits);
  CHECK(solid.describe() == "fits");
  // A point mass 0.3 m off a box whose farthest corner is 0.19 m from its centre.
  const InertiaFit outside = check_inertia_fit(box, link_parameters(m, frame * Vector3(0.3, 0, 0), Matrix3::Zero()));
  CHECK(outside.verdict == InertiaFit::Verdict::cannot_fit);
  CHECK(outside.describe() == "cannot fit (outside the bounding ellipsoid)");
  // A point mass at a corner: on the ellipsoid, beyond every grid point: undecided.
  const InertiaFit corner = check_inertia_fit(box, link_parameters(m, frame * (0.5 * e), Matrix3::Zero()));
  CHECK(corner.verdict == InertiaFit::Verdict::undecided);
  // The same solid inertia with its COM shifted out of the box cannot come from mass inside it.
  const InertiaFit shifted = check_inertia_fit(box, link_parameters(m, frame * Vector3(0, 0, 0.4), own));
  CHECK(shifted.verdict == InertiaFit::Verdict::cannot_fit);
}

TEST_CASE("geometry: an MJCF robot's geoms (box, cylinder, sphere, capsule) are its links' geometry, colliding or visual") {
  const auto dir = test::fresh_directory("geometry_mjcf");
  test::write_file(dir / "arm.xml", R"(<mujoco model="geoms">
  <worldbody>
    <body name="a" pos="0 0 0.1">
      <joint name="j1" type="hinge" axis="0 0 1" pos="0 0 0.05"/>
      <geom type="box" size="0.05 0.1 0.2" pos="0 0 0.2" euler="0 0 90" mass="2"/>
      <body name="b" pos="0 0 0.5">
        <joint name="j2" type="hinge" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.04" mass="1"/>
        <geom type="cylinder" size="0.02 0.05" pos="0 0 0.05" mass="0.1"/>
        <geom type="sphere" size="0.03" pos="0.3 0 0" contype="0" conaffinity="0" mass="0.2"/>
      </body>
    </body>
  </worldbody>
</mujoco>
)");
  const std::string file = (dir / "arm.xml").string();
  GeometryOptions collision;
  collision.elements = GeometryOptions::Elements::collision;
  const Robot robot = load_robot(file, {}, collision);
  REQUIRE(robot.joint_count() == 2);
  // Link a: the box, turned by 90 degrees about z, in a frame at the joint's anchor (0.05 above the body).
  const LinkGeometry& a = robot.links[0].geometry;
  REQUIRE(a.shapes.size() == 1);
  CHECK(a.origin == "collision");
  CHECK(a.shapes[0].kind == Shape::Kind::box);
  CHECK(a.bounds().min().isApprox(Vector3(-0.1, -0.05, -0.05), 1e-12));
  CHECK(a.bounds().max().isApprox(Vector3(0.1, 0.05, 0.35), 1e-12));
  CHECK(close(a.shapes[0].volume(), 0.1 * 0.2 * 0.4, 1e-12));
  // Link b: the capsule as its cylinder and two end spheres, and the cylinder; the sphere is visual.
  const LinkGeometry& b = robot.links[1].geometry;
  REQUIRE(b.shapes.size() == 4);
  CHECK(b.bounds().min().isApprox(Vector3(-0.04, -0.04, -0.04), 1e-12));
  CHECK(b.bounds().max().isApprox(Vector3(0.34, 0.04, 0.1), 1e-12));
  CHECK(b.contains(Vector3(0.15, 0, 0.039)));   // in the capsule's body
  CHECK(b.contains(Vector3(0.335, 0, 0.01)));   // in its end cap
  CHECK_FALSE(b.contains(Vector3(0.335, 0, 0.03)));  // outside the cap, inside its cylinder's box
  CHECK_FALSE(b.contains(Vector3(0.15, 0, 0.05)));
  CHECK(b.contains(Vector3(0, 0, 0.095)));      // the small cylinder
  GeometryOptions visual;
  visual.elements = GeometryOptions::Elements::visual;
  const Robot seen = load_robot(file, {}, visual);
  CHECK(seen.links[0].geometry.empty());
  REQUIRE(seen.links[1].geometry.shapes.size() == 1);
  CHECK(seen.links[1].geometry.shapes[0].kind == Shape::Kind::sphere);
  CHECK(seen.links[1].geometry.bounds().center().isApprox(Vector3(0.3, 0, 0), 1e-12));
  CHECK(load_robot(file).links[1].geometry.empty());  // GeometryOptions{} reads none
}

TEST_CASE("geometry: an MJCF geom cfw does not read (mesh, ellipsoid) is named in a warning") {
  const auto dir = test::fresh_directory("geometry_mjcf_unread");
  test::write_file(dir / "mesh.xml", R"(<mujoco model="m">
  <asset><mesh name="tet" vertex="0 0 0 1 0 0 0 1 0 0 0 1"/></asset>
  <worldbody>
    <body name="a">
      <joint name="j1" type="hinge" axis="0 0 1"/>
      <geom name="hull" type="mesh" mesh="tet" mass="1"/>
      <geom type="box" size="0.1 0.1 0.1" mass="1"/>
    </body>
  </worldbody>
</mujoco>
)");
  GeometryOptions collision;
  collision.elements = GeometryOptions::Elements::collision;
  const std::string file = (dir / "mesh.xml").string();
  const Robot robot = load_robot(file, {}, collision);
  CHECK(robot.links[0].geometry.shapes.size() == 1);
  const std::string expected = file + ": body 'a': its mesh geom 'hull' is not read as link geometry (cfw reads box, "
                                      "cylinder, sphere and capsule geoms)";
  CHECK(std::find(robot.warnings.begin(), robot.warnings.end(), expected) != robot.warnings.end());
  CHECK(load_robot(file).warnings.empty());  // no geometry asked for: nothing left out
}
