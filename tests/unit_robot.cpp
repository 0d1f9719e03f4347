#include "support.hpp"

#include <cfw/error.hpp>
#include <cfw/io.hpp>
#include <cfw/robot.hpp>
#include <cfw/yaml.hpp>

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <numbers>

using namespace cfw;

namespace {
const std::string kOneLink = R"(name: one
angle_unit: deg
gravity: [0, 0, -9.81]
links:
  - name: arm
    joint: revolute
    a: 0.5
    b: 0.1
    alpha: 90
    theta: 0
    mass: 2.0
    com: [-0.25, 0, 0]
    inertia: {xx: 0.01, yy: 0.05, zz: 0.05}
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  text.replace(text.find(from), from.size(), to);
  return text;
}
}  // namespace

TEST_CASE("robot: the shipped PUMA file is the embedded default, with the two inferred values") {
  const Robot file = load_robot(test::source_path("data/robots/puma560.yaml"));
  const Robot builtin = default_robot();
  REQUIRE(file.joint_count() == 6);
  CHECK(test::relative_difference(file.inertial_parameters(), builtin.inertial_parameters()) == 0);
  CHECK(builtin.links[1].com.x() == -0.292);
  CHECK(builtin.links[3].com.y() == 0.06);
  REQUIRE(builtin.links[0].dh.has_value());
  CHECK(builtin.links[0].dh->alpha == doctest::Approx(-std::numbers::pi / 2).epsilon(1e-15));
  CHECK(builtin.gravity == Vector3(0, 0, -9.81));
}

TEST_CASE("robot: file errors name the file, line and field") {
  CHECK(parse_robot(kOneLink, "one.yaml").links[0].joint == JointType::revolute);
  CHECK_THROWS_WITH_AS(parse_robot(replaced(kOneLink, "mass: 2.0", "mass: -2.0"), "one.yaml"),
                       "one.yaml:11: links[0].mass: must be positive, got -2", InputError);
  CHECK_THROWS_WITH_AS(parse_robot(replaced(kOneLink, "mass: 2.0", "mass: .nan"), "one.yaml"),
                       "one.yaml:11: links[0].mass: must be finite, got '.nan'", InputError);
  CHECK_THROWS_WITH_AS(parse_robot(replaced(kOneLink, "a: 0.5", "a: half"), "one.yaml"),
                       "one.yaml:7: links[0].a: expected a number, got 'half'", InputError);
  CHECK_THROWS_WITH_AS(parse_robot(replaced(kOneLink, "    b: 0.1\n", ""), "one.yaml"),
                       "one.yaml:5: links[0].b: missing required field", InputError);
  CHECK_THROWS_WITH_AS(parse_robot(replaced(kOneLink, "alpha: 90", "alpah: 90"), "one.yaml"),
                       doctest::Contains("one.yaml:9: links[0].alpah: unknown field (did you mean 'alpha'?)"), InputError);
  CHECK_THROWS_WITH_AS(parse_robot(replaced(kOneLink, "[-0.25, 0, 0]", "[-0.25, 0]"), "one.yaml"),
                       "one.yaml:12: links[0].com: expected a list of three numbers", InputError);
  CHECK_THROWS_WITH_AS(parse_robot(replaced(kOneLink, "joint: revolute", "joint: spherical"), "one.yaml"),
                       "one.yaml:6: links[0].joint: expected revolute or prismatic, got 'spherical'", InputError);
  CHECK_THROWS_WITH_AS(parse_robot("links: [\n", "bad.yaml"), doctest::Contains("bad.yaml:2: malformed YAML"), InputError);
  CHECK_THROWS_AS(load_robot("/nonexistent/robot.yaml"), InputError);
}

TEST_CASE("robot: a key given twice is refused naming both lines, at any depth") {
  // yaml-cpp keeps the first silently: mass 2 here, whatever the second says.
  CHECK_THROWS_WITH_AS(parse_robot(replaced(kOneLink, "    mass: 2.0\n", "    mass: 2.0\n    mass: 99\n"), "one.yaml"),
                       "one.yaml:12: links[0].mass: duplicate key 'mass' (first given at line 11); give each key once",
                       InputError);
  CHECK_THROWS_WITH_AS(parse_robot(replaced(kOneLink, "{xx: 0.01,", "{xx: 0.01, xx: 0.02,"), "one.yaml"),
                       "one.yaml:13: links[0].inertia.xx: duplicate key 'xx' (first given at line 13); give each key once",
                       InputError);
  CHECK_THROWS_WITH_AS(parse_robot("name: a\nname: b\n", "top.yaml"),
                       "top.yaml:2: name: duplicate key 'name' (first given at line 1); give each key once", InputError);
}

TEST_CASE("robot: the duplicate-key check visits an aliased node once (a billion laughs stays cheap)") {
  std::string laughs = "l0: &l0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]\n";
  for (int level = 1; level <= 9; ++level) {
    laughs += fmt::format("l{}: &l{} [", level, level);
    for (int k = 0; k < 10; ++k) laughs += fmt::format("{}*l{}", k ? ", " : "", level - 1);
    laughs += "]\n";
  }
  CHECK_THROWS_WITH_AS(parse_robot(laughs, "laughs.yaml"), doctest::Contains("laughs.yaml:1: l0: unknown field"),
                       InputError);
  CHECK_THROWS_WITH_AS(parse_robot("a: &m {x: 1, x: 2}\nb: *m\n", "alias.yaml"),
                       "alias.yaml:1: a.x: duplicate key 'x' (first given at line 1); give each key once", InputError);
}

TEST_CASE("robot: YAML nested beyond the parser's limit says so, not \"bad file\"") {
  const std::string deep = "links: " + std::string(600, '[') + std::string(600, ']') + "\n";
  CHECK_THROWS_WITH_AS(parse_robot(deep, "deep.yaml"),
                       "deep.yaml:1: malformed YAML: nested deeper than 499 levels (the YAML reader's limit)", InputError);
}

TEST_CASE("robot: bytes from a file are escaped in messages") {
  CHECK(printable("plain ascii, and UTF-8: \u00e9\u4e2d") == "plain ascii, and UTF-8: \u00e9\u4e2d");
  CHECK(printable("\x1b[2J\nfake\x7f\xff\xc3") == "\\x1b[2J\\nfake\\x7f\\xff\\xc3");
  CHECK(printable(printable("\x1b[2J")) == printable("\x1b[2J"));  // escaping twice changes nothing
  CHECK(printable("\xed\xa0\x80 \xc0\xaf") == "\\xed\\xa0\\x80 \\xc0\\xaf");  // a surrogate, an overlong '/'
  CHECK_THROWS_WITH_AS(parse_robot(replaced(kOneLink, "alpha: 90", "\x1b[31mred: 90"), "one.yaml"),
                       doctest::Contains("one.yaml:9: links[0].\\x1b[31mred: unknown field"), InputError);
}

TEST_CASE("robot: input files are read only when regular and at most 64 MiB, and named otherwise") {
  const auto dir = test::fresh_directory("robot_reader");
  const auto big = dir / "big.yaml";
  test::write_file(big, "name: big\n");
  std::filesystem::resize_file(big, kMaxInputFileBytes + 1);  // sparse: costs no disk
  const std::string too_big = big.string() + ": robot file of 67108865 bytes; input files may have at most 67108864 "
                              "bytes (64 MiB)";
  CHECK_THROWS_WITH_AS(load_robot(big.string()), too_big.c_str(), InputError);
  const std::string directory = dir.string() + ": is a directory; expected a robot file";
  CHECK_THROWS_WITH_AS(load_robot(dir.string()), directory.c_str(), InputError);
  CHECK_THROWS_WITH_AS(load_robot("/dev/zero"),
                       "/dev/zero: is not a regular file (a device, FIFO or socket); expected a robot file", InputError);
  std::filesystem::remove_all(dir);
}

TEST_CASE("robot: links that no rigid body can have are rejected by name") {
  // 0.01 + 0.05 < 0.1: principal moments break the triangle inequality.
  CHECK_THROWS_WITH_AS(parse_robot(replaced(kOneLink, "zz: 0.05", "zz: 0.1"), "one.yaml"),
                       doctest::Contains("one.yaml:13: links[0].inertia: link 'arm' is not realizable: principal moments "
                                         "violate the triangle inequality"),
                       InputError);
  CHECK_THROWS_WITH_AS(parse_robot(replaced(kOneLink, "xx: 0.01", "xx: -0.01"), "one.yaml"),
                       doctest::Contains("inertia about the COM is not positive definite"), InputError);
}

TEST_CASE("yaml: the public field readers (the kernel's, bench's and the points files') name prefix, file, line and field") {
  const YAML::Node root = parse_yaml("mass: x\ncom: [1, 2]\nmasss: 1\n? [a, b]\n: 2\n", "f.yaml");
  const yaml::Context c{"f.yaml", "model m: "};
  CHECK(c.at(root["com"], "com") == "f.yaml:2: com");
  CHECK_THROWS_WITH_AS(yaml::real(c, root["mass"], "mass"), "model m: f.yaml:1: mass: expected a number, got 'x'", InputError);
  CHECK_THROWS_WITH_AS(yaml::vector3(c, root["com"], "com"), "model m: f.yaml:2: com: expected a list of three numbers",
                       InputError);
  CHECK_THROWS_WITH_AS(yaml::required(c, root, "link", "inertia"), "model m: f.yaml:1: link.inertia: missing required field",
                       InputError);
  CHECK_THROWS_WITH_AS(yaml::check_keys(c, root, "", {"mass", "com", "masss"}),
                       "model m: f.yaml:4: (top level): expected field names, got a list or mapping as a key", InputError);
  CHECK_THROWS_WITH_AS(yaml::check_keys(c, parse_yaml("masss: 1\n", "f.yaml"), "", {"mass", "com"}),
                       "model m: f.yaml:1: masss: unknown field (did you mean 'mass'?); expected one of mass, com", InputError);
  CHECK(yaml::real_or(c, root, "", "absent", 2.5) == 2.5);
}

TEST_CASE("robot: inertial parameters round-trip and realizability checks") {
  const Robot robot = test::random_robot(5, 2, true);
  const Robot back = robot.with_inertial_parameters(robot.inertial_parameters());
  for (Index i = 0; i < 5; ++i) {
    CHECK(back.links[i].mass == doctest::Approx(robot.links[i].mass).epsilon(1e-14));
    CHECK(test::relative_difference(back.links[i].com, robot.links[i].com) < 1e-13);
    CHECK(test::relative_difference(back.links[i].inertia_com, robot.links[i].inertia_com) < 1e-12);
    CHECK(check_realizability(robot.inertial_parameters().segment<10>(10 * i)).realizable());
    CHECK(check_realizability(robot.inertial_parameters().segment<10>(10 * i)).pseudo_inertia_psd);
  }
  // Negative second moment along x: the pseudo-inertia is indefinite.
  const Eigen::Matrix<double, 10, 1> flat = link_parameters(1.0, Vector3::Zero(), Vector3(0.3, 0.05, 0.05).asDiagonal());
  CHECK_FALSE(check_realizability(flat).triangle_inequality);
  CHECK_FALSE(check_realizability(flat).pseudo_inertia_psd);
  CHECK_FALSE(check_realizability(flat).realizable());
}

namespace {
// The ten parameters of point masses (mass, position), summed as a point-set model's map does:
// the COM inertia then carries the round-off of the parallel-axis shift.
Eigen::Matrix<double, 10, 1> point_masses(const std::vector<std::pair<double, Vector3>>& points) {
  Eigen::Matrix<double, 10, 1> sum = Eigen::Matrix<double, 10, 1>::Zero();
  for (const auto& [mass, position] : points) sum += link_parameters(mass, position, Matrix3::Zero());
  return sum;
}
}  // namespace

TEST_CASE("robot: point, line and lamina masses are degenerate, never flipped to 'not realizable' by round-off") {
  // Far from the origin (1e3 m) and close to it, light and heavy: the verdict is the same for all.
  for (const double scale : {1e-3, 1.0, 1e3}) {
    for (const double mass : {0.187, 1e4}) {
      INFO("scale " << scale << " mass " << mass);
      const Vector3 a = scale * Vector3(0.37, -1.21, 0.83), b = scale * Vector3(-0.52, 0.44, 1.07),
                    c = scale * Vector3(0.91, 0.13, -0.66);
      const Realizability point = check_realizability(point_masses({{mass, a}}));
      CHECK(point.realizable());
      CHECK(point.degenerate());
      CHECK(point.extent == Realizability::Extent::point);
      CHECK(point.describe().starts_with("degenerate (realizable only as an idealisation: a point mass"));
      const Realizability line = check_realizability(point_masses({{mass, a}, {0.3 * mass, b}}));
      CHECK(line.realizable());
      CHECK(line.extent == Realizability::Extent::line);
      CHECK(line.describe().find("mass on a line") != std::string::npos);
      const Realizability plane = check_realizability(point_masses({{mass, a}, {0.3 * mass, b}, {2 * mass, c}}));
      CHECK(plane.realizable());
      CHECK(plane.extent == Realizability::Extent::plane);
      const Realizability solid =
          check_realizability(point_masses({{mass, a}, {0.3 * mass, b}, {2 * mass, c}, {mass, Vector3::Zero()}}));
      CHECK(solid.realizable());
      CHECK_FALSE(solid.degenerate());
      CHECK(solid.describe().starts_with("realizable ("));
    }
  }
  // The allowance is the link's scale (mass x size^2), not its largest moment: a solid 1 kg link
  // of 1 m whose smallest second moment is 1e-6 kg m^2 is solid, and a negative one of that size
  // is not realizable, whatever the other moments are.
  const Matrix3 thin = Vector3(0.5, 0.5, 1.0 - 1e-6).asDiagonal();  // second moment 5e-7 kg m^2 along z
  CHECK(check_realizability(link_parameters(1.0, Vector3(1, 0, 0), thin)).extent == Realizability::Extent::solid);
  const Matrix3 impossible = Vector3(0.5, 0.5, 1.0 + 1e-6).asDiagonal();
  CHECK_FALSE(check_realizability(link_parameters(1.0, Vector3(1, 0, 0), impossible)).realizable());
  // The geometry's size widens the allowance: 1e-12 kg m^2 of negative second moment is round-off
  // for a 1 kg link 1 km long, and a violation for one within 1 mm of its origin.
  const Matrix3 barely = Vector3(1e-6, 1e-6, 2e-6 + 2e-12).asDiagonal();
  CHECK_FALSE(check_realizability(link_parameters(1.0, Vector3::Zero(), barely)).realizable());
  CHECK(check_realizability(link_parameters(1.0, Vector3::Zero(), barely), 1e3).realizable());
}

TEST_CASE("robot: a point-mass link in a robot file loads with a note saying it is degenerate") {
  const auto dir = test::fresh_directory("degenerate_link");
  // Lynxmotion AL5D's wrist: 0.187 kg with a zero inertia tensor.
  test::write_file(dir / "point.yaml", replaced(replaced(kOneLink, "mass: 2.0", "mass: 0.187"),
                                                "{xx: 0.01, yy: 0.05, zz: 0.05}", "{xx: 0, yy: 0, zz: 0}"));
  const Robot robot = load_robot((dir / "point.yaml").string());
  REQUIRE(robot.warnings.size() == 1);
  CHECK(robot.warnings[0].find("link 'arm' is degenerate (realizable only as an idealisation: a point mass") !=
        std::string::npos);
  CHECK(load_robot(test::source_path("data/robots/puma560.yaml")).warnings.empty());
}
