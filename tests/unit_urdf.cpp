#include "support.hpp"

#include <cfw/dynamics.hpp>
#include <cfw/error.hpp>
#include <cfw/mjcf.hpp>
#include <cfw/urdf.hpp>

#include <doctest/doctest.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <array>
#include <fstream>

using namespace cfw;

namespace {

using Parameters10 = Eigen::Matrix<double, 10, 1>;

// Reactions of two descriptions of one arm along random states. Joint frames of the two may differ
// by a rotation about the joint axis, so unless `componentwise` the comparison is of what does not
// depend on it: force and moment magnitudes and their components along the axis.
void check_same_reactions(const Robot& a, const Robot& b, bool componentwise) {
  REQUIRE(a.joint_count() == b.joint_count());
  const Trajectory states = test::random_states(a.joint_count(), 40, 3);
  for (Index s = 0; s < states.sample_count(); ++s) {
    const auto q = states.q.row(s).transpose(), qd = states.qd.row(s).transpose(), qdd = states.qdd.row(s).transpose();
    const auto wa = reaction_wrenches(a, q, qd, qdd), wb = reaction_wrenches(b, q, qd, qdd);
    for (Index j = 0; j < a.joint_count(); ++j) {
      INFO("sample " << s << " joint " << j + 1);
      const double scale = wa[j].norm();
      if (componentwise) {
        CHECK((wa[j] - wb[j]).norm() < 1e-12 * scale);
        continue;
      }
      CHECK(std::abs(wa[j].head<3>().norm() - wb[j].head<3>().norm()) < 1e-12 * scale);
      CHECK(std::abs(wa[j].tail<3>().norm() - wb[j].tail<3>().norm()) < 1e-12 * scale);
      CHECK(std::abs(wa[j][force_z] - wb[j][force_z]) < 1e-12 * scale);
      CHECK(std::abs(wa[j][moment_z] - wb[j][moment_z]) < 1e-12 * scale);
    }
  }
}

// URDF's rpy (R = Rz(yaw) Ry(pitch) Rx(roll)), written out here independently of the library.
std::string rpy(const Matrix3& r) {
  const double pitch = std::atan2(-r(2, 0), std::hypot(r(0, 0), r(1, 0)));
  return fmt::format("{} {} {}", std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0)));
}
std::string xyz(const Vector3& v) { return fmt::format("{} {} {}", v.x(), v.y(), v.z()); }
std::string inertia(const Matrix3& i) {
  return fmt::format(R"(ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}")", i(0, 0), i(0, 1), i(0, 2), i(1, 1),
                     i(1, 2), i(2, 2));
}

Matrix3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(Eigen::Vector4d(n(rng), n(rng), n(rng), n(rng)).normalized()).toRotationMatrix();
}

// The tool fixed to the last link of the arm built by `awkward_urdf`, in that link's URDF frame.
struct Tool {
  Placement frame;  // tool link frame
  double mass = 0.7;
  Vector3 com{0.01, -0.02, 0.05};
  Matrix3 inertia_com = Vector3(0.002, 0.003, 0.004).asDiagonal();
};

// The same arm as `robot` (standard DH) in URDF written the awkward way real files are: every
// link frame turned by a random rotation S_i (so joint axes are arbitrary, origins carry rpy,
// inertials have their own rotated frames), a world link fixed to the base, a tool fixed to the
// last link, and visuals that must survive a rewrite. Returns the text and the tool.
std::pair<std::string, Tool> awkward_urdf(const Robot& robot, unsigned seed) {
  std::mt19937 rng(seed);
  std::string out = R"(<?xml version="1.0"?>
<robot name="awkward">
  <link name="world"/>
  <joint name="bolted" type="fixed"><parent link="world"/><child link="base"/></joint>
  <link name="base"><visual><geometry><box size="0.3 0.3 0.1"/></geometry></visual></link>
)";
  // URDF frame of link i: C_i S_i, with C_i the DH joint frame after the motion (L_i = C_i LP_i).
  Matrix3 previous_s = Matrix3::Identity();
  Placement previous_lp;
  Tool tool;
  for (Index i = 0; i < robot.joint_count(); ++i) {
    const Link& link = robot.links[i];
    const Matrix3 s = random_rotation(rng);
    const Placement origin = Placement{previous_s.transpose(), Vector3::Zero()} * previous_lp * link.joint_placement *
                             Placement{s, Vector3::Zero()};
    const Vector3 axis = s.transpose() * Vector3::UnitZ();
    const Placement inertial = Placement{s.transpose(), Vector3::Zero()} * link.link_placement;
    const std::string parent = i == 0 ? "base" : robot.links[i - 1].name;
    out += fmt::format(R"(  <joint name="j{}" type="{}"><parent link="{}"/><child link="{}"/>
    <origin xyz="{}" rpy="{}"/><axis xyz="{}"/><limit lower="-3" upper="3" effort="100" velocity="2"/></joint>
  <link name="{}"><inertial><origin xyz="{}" rpy="{}"/><mass value="{}"/><inertia {}/></inertial>
    <visual><geometry><cylinder radius="0.05" length="0.2"/></geometry></visual></link>
)",
                       i + 1, i % 2 ? "revolute" : "continuous", parent, link.name, xyz(origin.translation),
                       rpy(origin.rotation), xyz(axis), link.name, xyz(inertial * link.com), rpy(inertial.rotation),
                       link.mass, inertia(link.inertia_com));
    previous_s = s;
    previous_lp = link.link_placement;
  }
  tool.frame = Placement{random_rotation(rng), Vector3(0.02, 0.01, 0.1)};
  out += fmt::format(R"(  <joint name="flange" type="fixed"><parent link="{}"/><child link="tool"/>
    <origin xyz="{}" rpy="{}"/></joint>
  <link name="tool"><inertial><origin xyz="{}"/><mass value="{}"/><inertia {}/></inertial></link>
</robot>
)",
                     robot.links.back().name, xyz(tool.frame.translation), rpy(tool.frame.rotation), xyz(tool.com),
                     tool.mass, inertia(tool.inertia_com));
  // The tool in the last DH link frame L_n = C_n LP_n, where the native robot keeps its data.
  tool.frame = previous_lp.inverse() * Placement{previous_s, Vector3::Zero()} * tool.frame;
  return {out, tool};
}

std::string urdf_text(const std::string& body) {
  return "<?xml version=\"1.0\"?>\n<robot name=\"bad\">\n" + body + "</robot>\n";
}
const std::string kMovingLink = R"(<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>)";

}  // namespace

TEST_CASE("urdf: the shipped PUMA URDF gives the native description's reactions, component by component") {
  const Robot native = load_robot(test::source_path("data/robots/puma560.yaml"));
  const Robot urdf = load_robot(test::source_path("data/robots/puma560.urdf"));
  REQUIRE(urdf.urdf != nullptr);
  CHECK(urdf.links[2].name == "link3");
  check_same_reactions(native, urdf, true);
  // The default trajectory's RMS table, as `cfw analyze` reports it.
  const RmsTable a = rms_table(reaction_history(native, default_trajectory(6)));
  const RmsTable b = rms_table(reaction_history(urdf, default_trajectory(6)));
  CHECK(test::relative_difference(a.force, b.force) < 1e-13);
  CHECK(test::relative_difference(a.moment, b.moment) < 1e-13);
}

TEST_CASE("urdf: arbitrary axes, rpy origins, rotated inertial frames and merged fixed links") {
  const Robot native = default_robot();
  const auto [text, tool] = awkward_urdf(native, 11);
  const Robot urdf = parse_urdf(text, "awkward.urdf");
  REQUIRE(urdf.joint_count() == 6);
  CHECK(urdf.urdf->merged.back() == std::vector<std::string>{"tool"});
  // The native arm carrying the same tool on its last link.
  Vector parameters = native.inertial_parameters();
  const Matrix3 r = tool.frame.rotation;
  parameters.tail<10>() += link_parameters(tool.mass, tool.frame * tool.com, r * tool.inertia_com * r.transpose());
  check_same_reactions(native.with_inertial_parameters(parameters), urdf, false);

  SUBCASE("a design written back changes only the inertials and reads back exactly") {
    Vector design = urdf.inertial_parameters();
    for (Index i = 0; i < design.size(); ++i) design[i] *= 1.0 + 0.01 * static_cast<double>(i % 7);
    const Robot optimized = urdf.with_inertial_parameters(design);
    const std::string written = to_urdf(optimized);
    const Robot back = parse_urdf(written, "optimized.urdf");
    CHECK(test::relative_difference(back.inertial_parameters(), design) < 1e-14);
    for (Index i = 0; i < 6; ++i) {
      CHECK((back.links[i].joint_placement.rotation - urdf.links[i].joint_placement.rotation).norm() == 0);
      CHECK((back.links[i].joint_placement.translation - urdf.links[i].joint_placement.translation).norm() == 0);
    }
    // Seven visuals and every joint survive; the tool's mass now lives in link6's inertial.
    std::size_t visuals = 0;
    for (std::size_t at = 0; (at = written.find("<visual>", at)) != std::string::npos; ++at) ++visuals;
    CHECK(visuals == 7);
    CHECK(written.find("<joint name=\"flange\" type=\"fixed\">") != std::string::npos);
    const std::size_t tool_link = written.find("<link name=\"tool\"");
    REQUIRE(tool_link != std::string::npos);
    CHECK(written.find("<inertial>", tool_link) == std::string::npos);
  }
}

TEST_CASE("urdf: a DH robot written as URDF reads back with the same reactions") {
  for (const unsigned seed : {1u, 2u}) {
    const Robot robot = test::random_robot(5, seed, true);  // standard and modified DH, prismatic joints
    Robot back = parse_urdf(to_urdf(robot), "written.urdf");
    REQUIRE(back.joint_count() == 5);
    CHECK(back.gravity == Vector3(0, 0, -9.81));  // URDF has no gravity; the random robot's is tilted
    back.gravity = robot.gravity;
    CHECK(back.links[1].joint == JointType::prismatic);
    check_same_reactions(robot, back, true);
  }
}

TEST_CASE("urdf: trees, loops, unsupported joints and unphysical links are refused, naming file, line and part") {
  const std::string arm = R"(  <link name="base"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
  <link name="a">)" + kMovingLink + "</link>\n";
  CHECK_NOTHROW(parse_urdf(urdf_text(arm), "ok.urdf"));
  CHECK_THROWS_WITH_AS(parse_urdf(urdf_text(arm + R"(  <joint name="j2" type="continuous"><parent link="a"/><child link="b"/></joint>
  <link name="b">)" + kMovingLink + R"(</link>
  <joint name="j3" type="prismatic"><parent link="a"/><child link="c"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <link name="c">)" + kMovingLink + "</link>\n"), "tree.urdf"),
                       doctest::Contains("tree.urdf:5: the moving joints form a tree: 'j2', 'j3' leave link 'a'; cfw analyses "
                                         "one serial chain: add --tip LINK with LINK one of a (the chain up to where "
                                         "the branches leave), b, c, e.g. --tip a"), InputError);
  CHECK_THROWS_WITH_AS(parse_urdf(urdf_text(arm + R"(  <joint name="j2" type="continuous"><parent link="base"/><child link="a"/></joint>
)"), "loop.urdf"),
                       doctest::Contains("loop.urdf:5: link 'a' is the child of joints 'j1' and 'j2': a closed loop"), InputError);
  CHECK_THROWS_WITH_AS(parse_urdf(urdf_text(R"(  <link name="base"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/></joint>
  <link name="a"><visual><geometry><box size="1 1 1"/></geometry></visual></link>
)"), "massless.urdf"),
                       doctest::Contains("massless.urdf:5: link 'a' has no mass"), InputError);
  CHECK_THROWS_WITH_AS(parse_urdf(urdf_text(R"(  <link name="base"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/></joint>
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.3"/></inertial></link>
)"), "triangle.urdf"),
                       doctest::Contains("triangle.urdf:5: link 'a' is not realizable: principal moments violate the triangle inequality"),
                       InputError);
  CHECK_THROWS_WITH_AS(parse_urdf(urdf_text("  <link name=\"base\">\n  <joint>\n"), "broken.urdf"),
                       doctest::Contains("broken.urdf:"), InputError);
  CHECK_THROWS_WITH_AS(parse_urdf("<robots/>", "root.urdf"), "root.urdf: expected a URDF <robot> element at the top", InputError);
  CHECK_THROWS_WITH_AS(parse_urdf(urdf_text("  <link name=\"base\"/>\n"), "still.urdf"),
                       "still.urdf: robot 'bad' has no revolute, continuous or prismatic joint", InputError);
  CHECK_THROWS_WITH_AS(parse_urdf(urdf_text(R"(  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/></joint>
  <link name="a">)" + kMovingLink + "</link>\n"), "limits.urdf"),
                       doctest::Contains("limits.urdf: not a valid URDF:"), InputError);
}

TEST_CASE("urdf: deep nesting and a DOCTYPE are refused before parsing, naming file and line") {
  const std::string arm = R"(  <link name="base"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
  <link name="a">)" + kMovingLink + "</link>\n";
  // 100 000 levels overflowed TinyXML's recursion (a segfault after 15 s of quadratic time).
  std::string deep;
  for (int i = 0; i < 100000; ++i) deep += "<a>";
  for (int i = 0; i < 100000; ++i) deep += "</a>";
  CHECK_THROWS_WITH_AS(parse_urdf(urdf_text(arm + "  <extra>\n" + deep + "\n  </extra>\n"), "deep.urdf"),
                       "deep.urdf:7: elements nested deeper than 100 levels; cfw reads URDFs nested at most 100 deep",
                       InputError);
  // At the limit, with comments, CDATA and attributes holding '>' or '/>', it still parses.
  std::string nested;
  for (int i = 0; i < 97; ++i) nested += "<g note=\"a > b/>\">";
  nested += "<!-- <x> --><![CDATA[<y>]]><leaf/>";
  for (int i = 0; i < 97; ++i) nested += "</g>";
  CHECK_NOTHROW(parse_urdf(urdf_text(arm + "  <extra>" + nested + "</extra>\n"), "nested.urdf"));
  CHECK_THROWS_WITH_AS(parse_urdf("<?xml version=\"1.0\"?>\n<!DOCTYPE robot [<!ENTITY m \"1\">]>\n" + urdf_text(arm),
                                  "doctype.urdf"),
                       "doctype.urdf:2: a DOCTYPE or other <!...> declaration: URDF files have none, and cfw does not "
                       "read them",
                       InputError);
}

TEST_CASE("urdf: cfw run --urdf-out writes the realizable optimum, and cfw analyze reads it back") {
  const auto dir = test::fresh_directory("urdf_out");
  const std::string robot = test::source_path("data/robots/puma560.urdf");
  const test::CommandResult run = test::run_cli("run --model sevenpoint --objective rms --solver ipopt --model-opt "
                                                "nonnegative=true --robot '" + robot + "' --urdf-out '" +
                                                (dir / "optimized.urdf").string() + "' --output '" +
                                                (dir / "result.json").string() + "'");
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  const test::CommandResult analyze = test::run_cli("analyze --robot '" + (dir / "optimized.urdf").string() +
                                                    "' --output '" + (dir / "analysis.json").string() + "'");
  INFO(analyze.output);
  REQUIRE(analyze.exit_code == 0);
  // The optimized row of result.json is the original row of the written design.
  const Robot written = load_robot((dir / "optimized.urdf").string());
  const Robot original = load_robot(robot);
  CHECK(written.joint_count() == 6);
  CHECK(test::relative_difference(written.inertial_parameters(), original.inertial_parameters()) > 1e-2);
  const nlohmann::json result = test::read_json(dir / "result.json"), analysis = test::read_json(dir / "analysis.json");
  const RmsTable rms = rms_table(reaction_history(written, default_trajectory(6)));
  for (Index j = 0; j < 6; ++j) {
    INFO("joint " << j + 1);
    CHECK(result["optimized"]["rms"]["force"][j].get<double>() == doctest::Approx(rms.force[j]).epsilon(1e-12));
    CHECK(result["optimized"]["rms"]["moment"][j].get<double>() == doctest::Approx(rms.moment[j]).epsilon(1e-12));
    CHECK(analysis["rms"]["force"][j].get<double>() == doctest::Approx(rms.force[j]).epsilon(1e-12));
    CHECK(analysis["rms"]["moment"][j].get<double>() == doctest::Approx(rms.moment[j]).epsilon(1e-12));
  }
}

TEST_CASE("urdf: every model's non-negative design written by --urdf-out is read back by cfw analyze with its reactions") {
  // Non-negative point masses pile onto few vertices: points, lines and laminas, which the verdict
  // calls degenerate (accepted), never "not realizable" by round-off. Signed designs are excepted:
  // they are not realizable, and cfw analyze refuses them. On the UR5 the point models' optima put
  // links on points and lines (the old verdict refused the forearm: "-6.2e-19 ... not positive definite").
  const std::string ur5 = "--robot " + test::source_path("data/robots/ur5.yaml");
  const std::vector<std::array<std::string, 3>> models{
      {"sevenpoint", "nonnegative=true", ur5},
      {"eightpoint", "nonnegative=true", ur5},
      {"fourpoint", "nonnegative=true", ur5},
      {"cloud", "nonnegative=true --model-opt points=" + test::source_path("plugins/models/cloud/puma560_grid.yaml"), ""},
      {"counterweight", "budget=5 --model-opt mounts=" + test::source_path("plugins/models/counterweight/puma560_mounts.yaml"), ""}};
  for (const auto& [model, options, robot] : models) {
    INFO(model);
    const auto dir = test::fresh_directory("urdf_out_" + model);
    const test::CommandResult run =
        test::run_cli("run " + robot + " --model " + model + " --model-opt " + options + " --objective rms --solver ipopt --urdf-out '" +
                      (dir / "design.urdf").string() + "' --output '" + (dir / "result.json").string() + "' --quiet");
    INFO(run.output);
    REQUIRE(run.exit_code == 0);
    const test::CommandResult analyze = test::run_cli("analyze --robot '" + (dir / "design.urdf").string() +
                                                      "' --output '" + (dir / "analysis.json").string() + "'");
    INFO(analyze.output);
    REQUIRE(analyze.exit_code == 0);
    const nlohmann::json result = test::read_json(dir / "result.json"), analysis = test::read_json(dir / "analysis.json");
    for (Index j = 0; j < 6; ++j) {
      CHECK(analysis["rms"]["force"][j].get<double>() ==
            doctest::Approx(result["optimized"]["rms"]["force"][j].get<double>()).epsilon(1e-12));
      CHECK(analysis["rms"]["moment"][j].get<double>() ==
            doctest::Approx(result["optimized"]["rms"]["moment"][j].get<double>()).epsilon(1e-12));
    }
    for (const nlohmann::json& link : result["optimized"]["links"]) CHECK(link["realizable"].get<bool>());
  }
}

namespace {

std::string read_text(const std::string& relative) {
  std::ifstream in(test::source_path(relative));
  REQUIRE(in);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void replace_once(std::string& text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE_MESSAGE(at != std::string::npos, from);
  REQUIRE(text.find(from, at + 1) == std::string::npos);
  text.replace(at, from.size(), to);
}

// bravo7_gripper.urdf with masses given to its fingers (the file has none), so that where they are
// locked changes the reactions of the arm.
std::string bravo_with_heavy_fingers() {
  std::string text = read_text("tests/data/example-robot-data/bravo7_gripper.urdf");
  replace_once(text, "<link name=\"bravo_finger1_link\">",
               "<link name=\"bravo_finger1_link\"><inertial><origin xyz=\"0.07 0.02 0.01\" rpy=\"0.3 0 0.2\"/><mass "
               "value=\"0.4\"/><inertia ixx=\"0.0002\" ixy=\"0\" ixz=\"0\" iyy=\"0.0009\" iyz=\"0\" izz=\"0.001\"/></inertial>");
  replace_once(text, "<link name=\"bravo_finger2_link\">",
               "<link name=\"bravo_finger2_link\"><inertial><origin xyz=\"0.06 -0.03 0\"/><mass value=\"0.3\"/><inertia "
               "ixx=\"0.0001\" ixy=\"0\" ixz=\"0\" iyy=\"0.0007\" iyz=\"0\" izz=\"0.0007\"/></inertial>");
  return text;
}

// The same file frozen by hand: the finger joints made fixed, their origins turned by the value
// about the axis (<axis> is in the joint frame: R_origin * R(axis, value)).
std::string frozen(std::string text, double finger1, double finger2) {
  const auto freeze = [&](const std::string& joint, const std::string& origin, const Vector3& xyz_value,
                          const Vector3& rpy_value, const Vector3& axis, double value) {
    const Matrix3 r = (Eigen::AngleAxisd(rpy_value.z(), Vector3::UnitZ()) * Eigen::AngleAxisd(rpy_value.y(), Vector3::UnitY()) *
                       Eigen::AngleAxisd(rpy_value.x(), Vector3::UnitX()) * Eigen::AngleAxisd(value, axis))
                          .toRotationMatrix();
    replace_once(text, "<joint name=\"" + joint + "\" type=\"revolute\">", "<joint name=\"" + joint + "\" type=\"fixed\">");
    replace_once(text, origin, fmt::format(R"(<origin xyz="{}" rpy="{}"/>)", xyz(xyz_value), rpy(r)));
  };
  freeze("bravo_finger1_joint", R"(<origin xyz="0.0 -0.033 0" rpy="0 1.57 0"/>)", Vector3(0, -0.033, 0),
         Vector3(0, 1.57, 0), -Vector3::UnitZ(), finger1);
  freeze("bravo_finger2_joint", R"(<origin xyz="0 0.033 0" rpy="0 1.57 0"/>)", Vector3(0, 0.033, 0), Vector3(0, 1.57, 0),
         Vector3::UnitZ(), finger2);
  return text;
}

}  // namespace

TEST_CASE("urdf: --tip in a tree locks the joints off the chain and merges their links at that pose") {
  const std::string text = bravo_with_heavy_fingers();
  ChainSelection selection;
  selection.tip = "link7";
  SUBCASE("without --tip the tree is refused, naming where the branches leave and the option to add") {
    CHECK_THROWS_WITH_AS(parse_urdf(text, "bravo.urdf"),
                         doctest::Contains("bravo.urdf:234: the moving joints form a tree: 'bravo_finger1_joint', "
                                           "'bravo_finger2_joint' leave link 'bravo_finger_jaws_base_link' (fixed to "
                                           "'link7'); cfw analyses one serial chain: add --tip LINK with LINK one of link7 "
                                           "(the chain up to where the branches leave), bravo_finger1_link, "
                                           "bravo_finger2_link, e.g. --tip link7"),
                         InputError);
  }
  SUBCASE("the file as published: fingers without mass, locked at 0") {
    const Robot robot = parse_urdf(read_text("tests/data/example-robot-data/bravo7_gripper.urdf"), "bravo.urdf", selection);
    REQUIRE(robot.joint_count() == 6);
    CHECK(robot.links.back().name == "link7");
    REQUIRE(robot.locked.size() == 2);
    CHECK(robot.locked[0].name == "bravo_finger1_joint");
    CHECK(robot.locked[0].value == 0);
    CHECK(robot.locked[1].name == "bravo_finger2_joint");
    CHECK(robot.links.back().file_joint.merged ==
          std::vector<std::string>{"force_torque_sensor", "bravo_finger_jaws_base_link", "bravo_finger1_link",
                                   "bravo_finger2_link", "grasping_poing"});
    check_same_reactions(robot, parse_urdf(frozen(read_text("tests/data/example-robot-data/bravo7_gripper.urdf"), 0, 0), "frozen.urdf"), true);
  }
  // Default (0, clamped into [0, 1]), inside the limits, and at the upper limit.
  for (const auto& [finger1, finger2] : {std::pair{0.0, 0.0}, std::pair{0.35, 0.8}, std::pair{1.0, 1.0}}) {
    CAPTURE(finger1);
    CAPTURE(finger2);
    ChainSelection locked = selection;
    if (finger1 != 0) locked.locks = {{"bravo_finger1_joint", finger1}, {"bravo_finger2_joint", finger2}};
    const Robot robot = parse_urdf(text, "bravo.urdf", locked);
    REQUIRE(robot.joint_count() == 6);
    CHECK(robot.locked[1].value == finger2);
    CHECK(robot.locked[1].reason == (finger1 != 0 ? "--lock" : "default: 0 clamped into its limits"));
    const Robot by_hand = parse_urdf(frozen(text, finger1, finger2), "frozen.urdf");
    REQUIRE(by_hand.joint_count() == 6);
    check_same_reactions(robot, by_hand, true);
  }
  // The finger pose matters (the comparison above would pass for any pose otherwise).
  ChainSelection open = selection;
  open.locks = {{"bravo_finger1_joint", 1.0}};
  CHECK((parse_urdf(text, "bravo.urdf", open).inertial_parameters() - parse_urdf(text, "bravo.urdf", selection).inertial_parameters())
            .norm() > 1e-5);
}

TEST_CASE("urdf: --base, --tip and --lock name what they refer to") {
  const std::string text = bravo_with_heavy_fingers();
  const auto refused = [&](ChainSelection selection) { return parse_urdf(text, "bravo.urdf", selection); };
  CHECK_THROWS_WITH_AS(refused({"", "link9", {}, false}), doctest::Contains("bravo.urdf: --tip 'link9': no link of that name; links: "), InputError);
  CHECK_THROWS_WITH_AS(refused({"link3", "link2", {}, false}), "bravo.urdf: --tip 'link2' is not below --base 'link3'", InputError);
  CHECK_THROWS_WITH_AS(refused({"", "link7", {{"finger", 0.1}}, false}),
                       doctest::Contains("bravo.urdf: --lock finger=0.1: no joint of that name; moving joints: "), InputError);
  CHECK_THROWS_WITH_AS(refused({"", "link7", {{"joint3", 0.1}}, false}),
                       doctest::Contains("--lock joint3: joint 'joint3' is on the chain from 'link1' to 'link7'"), InputError);
  CHECK_THROWS_WITH_AS(refused({"", "link7", {{"bravo_finger1_joint", 1.5}}, false}),
                       doctest::Contains("--lock bravo_finger1_joint=1.5: outside the joint's limits [0, 1]"), InputError);
  CHECK_THROWS_WITH_AS(refused({"", "link7", {{"FT_fixed_1", 0}}, false}),
                       doctest::Contains("--lock FT_fixed_1=0: joint 'FT_fixed_1' is fixed"), InputError);
  // Locking both fingers leaves one chain: no --tip needed.
  const Robot locked = refused({"", "", {{"bravo_finger1_joint", 0.2}, {"bravo_finger2_joint", 0.2}}, false});
  CHECK(locked.joint_count() == 6);
  // A --base inside the arm: the joints above it are locked too, and gravity is turned into the
  // base link's frame (joint2 about y by 1 rad, the rest as at 0).
  const Robot upper = refused({"link3", "link7", {{"joint2", 1.0}}, false});
  const Robot upper_at_zero = refused({"link3", "link7", {}, false});
  REQUIRE(upper.joint_count() == 4);
  CHECK(upper.links.front().file_joint.name == "joint3");
  CHECK(std::abs(upper.gravity.norm() - 9.81) < 1e-12);
  CHECK(std::abs(upper.gravity.dot(upper_at_zero.gravity) - 9.81 * 9.81 * std::cos(1.0)) < 1e-9);
  CHECK(upper.locked.front().name == "joint1");
  CHECK(upper.locked[1].name == "joint2");
  CHECK(upper.locked[1].value == 1.0);
}

TEST_CASE("urdf: the files people have: xacro, empty, nameless, missing and placeholder inertials, merged parts, mimic, floating base") {
  const std::string arm = R"(  <link name="base"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
  <link name="a">)" + kMovingLink + "</link>\n";
  CHECK_THROWS_WITH_AS(parse_urdf(" \n\t\n", "empty.urdf"), "empty.urdf: empty file: expected a URDF <robot> element", InputError);
  // Xacro is known by its namespace, whatever the prefix: its elements, or with it declared ${...}
  // and $(...) in attributes.
  const std::string ns = "\"http://www.ros.org/wiki/xacro\"";
  CHECK_THROWS_WITH_AS(parse_urdf("<?xml version=\"1.0\"?>\n<robot xmlns:xacro=" + ns + " name=\"r\">\n"
                                  "  <xacro:include filename=\"arm.xacro\"/>\n</robot>\n", "arm.urdf.xacro"),
                       "arm.urdf.xacro:3: a xacro file (<xacro:include>, a xacro element): expand it with xacro first "
                       "(xacro FILE > robot.urdf)",
                       InputError);
  CHECK_THROWS_WITH_AS(parse_urdf("<robot xmlns:x=" + ns + " name=\"r\">\n" + arm + "  <x:macro name=\"m\"/>\n</robot>", "x.urdf"),
                       doctest::Contains("x.urdf:5: a xacro file (<x:macro>, a xacro element)"), InputError);
  CHECK_THROWS_WITH_AS(parse_urdf("<robot xmlns:xacro=" + ns + " name=\"r\">\n<link name=\"${prefix}base\"/></robot>", "p.urdf"),
                       "p.urdf:2: a xacro file (name=\"${prefix}base\", a xacro expression): expand it with xacro first "
                       "(xacro FILE > robot.urdf)",
                       InputError);
  CHECK_THROWS_WITH_AS(parse_urdf("<robot xmlns:xacro=" + ns + " name=\"r\">\n" + arm +
                                      "<link name=\"tool\"><visual><geometry><mesh filename=\"$(find arm)/tool.stl\"/>"
                                      "</geometry></visual></link></robot>", "find.urdf"),
                       doctest::Contains("find.urdf:5: a xacro file (filename=\"$(find arm)/tool.stl\""), InputError);
  // xacro's own output keeps the namespace declaration (kinova.urdf does): that alone is fine, and so
  // is "${" or "<xacro:" in a comment of a plain URDF.
  CHECK_NOTHROW(parse_urdf("<robot xmlns:xacro=" + ns + " name=\"r\">\n" + arm + "</robot>", "expanded.urdf"));
  CHECK_NOTHROW(parse_urdf("<robot name=\"r\">\n  <!-- generated from arm.xacro: ${prefix} was '', <xacro:arm/> -->\n" + arm +
                           "</robot>", "comment.urdf"));
  CHECK_NOTHROW(load_robot(test::source_path("tests/data/example-robot-data/kinova.urdf")));
  CHECK_THROWS_WITH_AS(parse_urdf("<?xml version=\"1.0\"?>\n<robot>\n" + arm + "</robot>\n", "nameless.urdf"),
                       "nameless.urdf:2: the <robot> element has no name attribute: URDF requires one, e.g. <robot name=\"arm\">",
                       InputError);
  // Every moving link without mass, all at once (ROS-Industrial files lack every inertial).
  CHECK_THROWS_WITH_AS(parse_urdf(urdf_text(R"(  <link name="base"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/></joint>
  <link name="a"/>
  <joint name="j2" type="continuous"><parent link="a"/><child link="b"/></joint>
  <link name="b">)" + kMovingLink + R"(</link>
  <joint name="j3" type="continuous"><parent link="b"/><child link="c"/></joint>
  <link name="c"/>
)"), "bare.urdf"),
                       "bare.urdf:5: 2 of the 3 moving links have no mass (a, c): every moving link needs an <inertial>",
                       InputError);
  // Identical inertias on every moving link: loaded, with a warning.
  const Robot placeholder = parse_urdf(urdf_text(arm + R"(  <joint name="j2" type="continuous"><parent link="a"/><child link="b"/></joint>
  <link name="b">)" + kMovingLink + "</link>\n"), "kr.urdf");
  REQUIRE(placeholder.warnings.size() == 1);
  CHECK(placeholder.warnings[0] == "kr.urdf: every moving link has the same inertia (ixx 0.1 iyy 0.1 izz 0.1, mass 1 kg): "
                                   "placeholder values, not the robot's; the reactions are only as good as the mass data");
  CHECK(parse_urdf(urdf_text(arm), "one.urdf").warnings.empty());
  // A merged link is checked on its own: the sum with its parent would pass.
  CHECK_THROWS_WITH_AS(parse_urdf(urdf_text(arm + R"(  <joint name="motor" type="fixed"><parent link="a"/><child link="m"/></joint>
  <link name="m"><inertial><mass value="0.1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.003"/></inertial></link>
)"), "talos.urdf"),
                       doctest::Contains("talos.urdf:7: link 'm' (merged into 'a') is not realizable: principal moments "
                                         "violate the triangle inequality"), InputError);
  // A mimic joint of the chain follows its leader in q, qd and qdd.
  const Robot mimic = parse_urdf(urdf_text(arm + R"(  <joint name="j2" type="continuous"><parent link="a"/><child link="b"/><origin xyz="0.2 0 0"/><mimic joint="j1" multiplier="-2" offset="0.1"/></joint>
  <link name="b"><inertial><mass value="0.5"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.2"/></inertial></link>
)"), "mimic.urdf");
  REQUIRE(mimic.links[1].mimic);
  CHECK(mimic.links[1].mimic->leader == 0);
  Trajectory states = test::random_states(2, 5, 4);
  follow_mimic_joints(mimic, states);
  CHECK((states.q.col(1) - (-2 * states.q.col(0).array() + 0.1).matrix()).norm() < 1e-15);
  CHECK((states.qd.col(1) + 2 * states.qd.col(0)).norm() < 1e-15);
  CHECK((states.qdd.col(1) + 2 * states.qdd.col(0)).norm() < 1e-15);
  CHECK_THROWS_WITH_AS(parse_urdf(urdf_text(arm + R"(  <joint name="j2" type="continuous"><parent link="a"/><child link="b"/><mimic joint="j9"/></joint>
  <link name="b">)" + kMovingLink + "</link>\n"), "lost.urdf"),
                       doctest::Contains("lost.urdf:6: joint 'j2' on the chain mimics 'j9', which is not on the chain"), InputError);
  // A floating root is refused, or welded with --fixed-base: the same as a fixed joint there.
  const std::string flying = R"(  <link name="world"/>
  <joint name="fly" type="floating"><parent link="world"/><child link="base"/><origin xyz="1 2 3" rpy="0.1 0.2 0.3"/></joint>
)" + arm;
  CHECK_THROWS_WITH_AS(parse_urdf(urdf_text(flying), "fly.urdf"),
                       "fly.urdf:4: joint 'fly' is floating and on the chain: cfw analyses fixed-base arms; --fixed-base "
                       "welds it at its <origin>",
                       InputError);
  ChainSelection to_a;
  to_a.tip = "a";
  CHECK_THROWS_WITH_AS(parse_urdf(urdf_text(flying), "fly.urdf", to_a), doctest::Contains("fly.urdf:4: joint 'fly' is floating and on the chain"),
                       InputError);
  ChainSelection weld;
  weld.fixed_base = true;
  const Robot welded = parse_urdf(urdf_text(flying), "fly.urdf", weld);
  std::string bolted = flying;
  replace_once(bolted, "type=\"floating\"", "type=\"fixed\"");
  check_same_reactions(welded, parse_urdf(urdf_text(bolted), "bolted.urdf"), true);
  REQUIRE(welded.locked.size() == 1);
  CHECK(welded.locked[0].reason == "--fixed-base: welded at its origin");
}

TEST_CASE("urdf: floating and planar joints off the chain are locked at their origin, like other joints off it") {
  // A tool on a floating joint and a planar one below the last link, and an object floating beside
  // the arm: each held at its <origin>, so the arm equals the same file with fixed joints there.
  const std::string arm = R"(  <link name="base"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/></joint>
  <link name="a">)" + kMovingLink + R"(</link>
  <joint name="tool_mount" type="floating"><parent link="a"/><child link="tool"/><origin xyz="0.3 0 0.1" rpy="0.2 0 0"/></joint>
  <link name="tool"><inertial><origin xyz="0 0 0.2"/><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.15"/></inertial></link>
  <joint name="slider" type="planar"><parent link="tool"/><child link="pad"/><origin xyz="0 0.1 0"/><axis xyz="0 0 1"/></joint>
  <link name="pad"><inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="box_free" type="floating"><parent link="base"/><child link="box"/><origin xyz="1 0 0"/></joint>
  <link name="box">)" + kMovingLink + "</link>\n";
  const Robot robot = parse_urdf(urdf_text(arm), "tool.urdf");
  REQUIRE(robot.joint_count() == 1);
  CHECK(robot.links[0].file_joint.merged == std::vector<std::string>{"tool", "pad"});
  REQUIRE(robot.locked.size() == 3);
  for (const LockedJoint& locked : robot.locked) CHECK(locked.reason == "off the chain: held at its origin");
  std::string fixed = arm;
  replace_once(fixed, "name=\"tool_mount\" type=\"floating\"", "name=\"tool_mount\" type=\"fixed\"");
  replace_once(fixed, "type=\"planar\"", "type=\"fixed\"");
  replace_once(fixed, "name=\"box_free\" type=\"floating\"", "name=\"box_free\" type=\"fixed\"");
  check_same_reactions(robot, parse_urdf(urdf_text(fixed), "fixed.urdf"), true);
  // With --tip, the same: only the joints between --base and --tip are the chain.
  ChainSelection to_a;
  to_a.tip = "a";
  check_same_reactions(robot, parse_urdf(urdf_text(arm), "tool.urdf", to_a), true);
  // --tip through a floating joint: on the chain, refused.
  ChainSelection to_tool;
  to_tool.tip = "tool";
  CHECK_THROWS_WITH_AS(parse_urdf(urdf_text(arm), "tool.urdf", to_tool),
                       doctest::Contains("tool.urdf:6: joint 'tool_mount' is floating and on the chain"), InputError);
}

TEST_CASE("mjcf: the PUMA as MJCF, compiled by MuJoCo, gives the YAML's and the URDF's reactions") {
  const Robot native = load_robot(test::source_path("data/robots/puma560.yaml"));
  const Robot urdf = load_robot(test::source_path("data/robots/puma560.urdf"));
  const Robot mjcf = load_robot(test::source_path("data/robots/puma560.xml"));
  REQUIRE(mjcf.joint_count() == 6);
  CHECK(mjcf.name == native.name);
  CHECK(mjcf.source == test::source_path("data/robots/puma560.xml"));
  CHECK(mjcf.links[3].file_joint.name == "joint4");
  CHECK(mjcf.links[3].file_joint.type == "hinge");
  CHECK(mjcf.gravity == Vector3(0, 0, -9.81));
  check_same_reactions(native, mjcf, true);
  check_same_reactions(urdf, mjcf, true);
  const RmsTable a = rms_table(reaction_history(native, default_trajectory(6)));
  const RmsTable b = rms_table(reaction_history(mjcf, default_trajectory(mjcf)));
  CHECK(test::relative_difference(a.force, b.force) < 1e-12);
  CHECK(test::relative_difference(a.moment, b.moment) < 1e-12);
  // --urdf-out for an MJCF robot: a URDF written from the placements, read back to the same arm.
  check_same_reactions(mjcf, parse_urdf(to_urdf(mjcf), "written.urdf"), true);
  // The committed file is what --mjcf-out writes from the YAML (README: the command, from the root).
  Robot relative = native;
  relative.source = "data/robots/puma560.yaml";
  CHECK(to_mjcf(relative) == read_text("data/robots/puma560.xml"));
}

TEST_CASE("mjcf: --mjcf-out writes any robot so that MuJoCo compiles it to the same arm") {
  const auto dir = test::fresh_directory("mjcf_out");
  const auto round_trip = [&](const Robot& robot, const std::string& name) {
    test::write_file(dir / name, to_mjcf(robot));
    return load_robot((dir / name).string());
  };
  // Random arms with rotated, non-diagonal inertias and prismatic joints: the same reactions,
  // component by component (the bodies sit at the joint frames).
  for (const unsigned seed : {1u, 2u}) {
    const Robot robot = test::random_robot(5, seed, true);
    const Robot back = round_trip(robot, fmt::format("random{}.xml", seed));
    check_same_reactions(robot, back, true);
    for (Index i = 0; i < robot.joint_count(); ++i) CHECK(back.links[i].joint == robot.links[i].joint);
  }
  // A URDF arm with limits, a merged tool and a mimic joint: limits as ranges, the mimic as a joint
  // equality (MuJoCo's; cfw's reader leaves it out, so the follower is a joint of its own there).
  const Robot urdf = parse_urdf(urdf_text(R"(  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 1 1"/><origin xyz="0 0 0.3" rpy="0.1 0.2 0.3"/><limit lower="-1" upper="2" effort="1" velocity="3"/></joint>
  <link name="a"><inertial><origin xyz="0.1 0.2 0" rpy="0.3 0 0.5"/><mass value="2"/><inertia ixx="0.1" ixy="0.01" ixz="0" iyy="0.2" iyz="0.02" izz="0.15"/></inertial></link>
  <joint name="tool" type="fixed"><parent link="a"/><child link="t"/><origin xyz="0.5 0 0"/></joint>
  <link name="t">)" + kMovingLink + R"(</link>
  <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/><limit lower="0" upper="0.2" effort="1" velocity="1"/><mimic joint="j1" multiplier="0.1" offset="0.05"/></joint>
  <link name="b">)" + kMovingLink + "</link>\n"), "arm.urdf");
  const std::string text = to_mjcf(urdf);
  CHECK(text.find(R"(<joint joint1="j2" joint2="j1" polycoef="0.05 0.1 0 0 0"/>)") != std::string::npos);
  const Robot back = round_trip(urdf, "arm.xml");
  check_same_reactions(urdf, back, true);
  CHECK(back.links[0].file_joint.limits.lower == -1);
  CHECK(back.links[0].file_joint.limits.upper == 2);
  CHECK(back.links[1].file_joint.limits.upper == 0.2);
  CHECK(back.links[1].file_joint.name == "j2");
}

TEST_CASE("mjcf: joints, anchors, ranges, gravity and the joints cfw cannot take") {
  const auto dir = test::fresh_directory("mjcf");
  const auto write = [&](const std::string& name, const std::string& body, const std::string& option = "") {
    test::write_file(dir / name, "<mujoco model=\"m\"><compiler angle=\"radian\"/>" + option + "<worldbody>" + body +
                                     "</worldbody></mujoco>\n");
    return (dir / name).string();
  };
  const std::string inertial = R"(<inertial pos="0.1 0.02 0.3" quat="0.9 0.1 0.3 0.2" mass="2" diaginertia="0.03 0.04 0.05"/>)";
  // A hinge with an anchor off the body origin and a reference angle, then a limited slide: the
  // same arm written as URDF by hand (joint origins at the anchors).
  const std::string arm = write("arm.xml", R"(<body name="a" pos="0 0 0.5" quat="0.9 0 0.3 0"><joint name="h" type="hinge" axis="0 1 1" pos="0.1 0 0" ref="0.4" limited="true" range="-1 2"/>)" +
                                               inertial + R"(<body name="b" pos="0.3 0 0"><joint name="s" type="slide" axis="1 0 0" limited="true" range="0 0.2"/>)" +
                                               inertial + "</body></body>", R"(<option gravity="0 -9.81 -1"/>)");
  const Robot robot = load_robot(arm);
  REQUIRE(robot.joint_count() == 2);
  CHECK(robot.gravity == Vector3(0, -9.81, -1));
  CHECK(robot.links[0].file_joint.limits.lower == -1);
  CHECK(robot.links[0].file_joint.limits.upper == 2);
  CHECK(robot.links[1].file_joint.type == "slide");
  CHECK(robot.links[1].joint == JointType::prismatic);
  CHECK(robot.links[1].file_joint.limits.upper == 0.2);
  // MuJoCo: the body turns about the anchor by q - ref. Check one pose by forward kinematics of
  // the COM of body a against the definition.
  {
    const double q = 0.7;
    const Eigen::Quaterniond body(0.9, 0, 0.3, 0), inertia(0.9, 0.1, 0.3, 0.2);
    const Vector3 anchor(0.1, 0, 0), axis = Vector3(0, 1, 1).normalized();
    const Matrix3 r = body.normalized().toRotationMatrix();
    const Matrix3 turn = Eigen::AngleAxisd(q - 0.4, axis).toRotationMatrix();
    const Vector3 com_world = Vector3(0, 0, 0.5) + r * (anchor + turn * (Vector3(0.1, 0.02, 0.3) - anchor));
    // The same from cfw's link placements.
    const Link& link = robot.links[0];
    const Placement frame = link.joint_placement * Placement{Eigen::AngleAxisd(q, Vector3::UnitZ()).toRotationMatrix(), Vector3::Zero()} *
                            link.link_placement;
    CHECK((frame * link.com - com_world).norm() < 1e-14);
    CHECK(std::abs(link.mass - 2) < 1e-15);
    const Matrix3 expected = frame.rotation.transpose() * r * turn * inertia.normalized().toRotationMatrix() *
                             Vector3(0.03, 0.04, 0.05).asDiagonal() * inertia.normalized().toRotationMatrix().transpose() *
                             turn.transpose() * r.transpose() * frame.rotation;
    CHECK((link.inertia_com - expected).norm() < 1e-14);
  }
  CHECK_THROWS_WITH_AS(load_robot(write("two.xml", R"(<body name="a"><joint name="x" axis="1 0 0"/><joint name="y" axis="0 1 0"/>)" + inertial + "</body>")),
                       doctest::Contains("two.xml: body 'a' has 2 joints: cfw needs at most one joint per body"), InputError);
  CHECK_THROWS_WITH_AS(load_robot(write("bad.xml", "<body name=\"a\"><joint type=\"spiral\"/></body>")),
                       doctest::Contains("bad.xml: MuJoCo's compiler refused it: "), InputError);
  // A free root (a mobile or flying base): refused, or welded at its compiled pose with --fixed-base.
  const std::string flying = write("fly.xml", R"(<body name="base" pos="1 2 3"><freejoint name="float"/>)" + inertial +
                                                  R"(<body name="a"><joint name="h" axis="0 0 1"/>)" + inertial + "</body></body>");
  CHECK_THROWS_WITH_AS(load_robot(flying),
                       doctest::Contains("joint 'float' is floating and on the chain: cfw analyses fixed-base arms; "
                                         "--fixed-base welds it"),
                       InputError);
  ChainSelection weld;
  weld.fixed_base = true;
  const Robot welded = load_robot(flying, weld);
  CHECK(welded.joint_count() == 1);
  CHECK((welded.links[0].joint_placement.translation - Vector3(1, 2, 3)).norm() < 1e-15);
  // Ball and free joints off the chain are held at their compiled pose: a ball-jointed wrist body
  // below the last hinge and a free object beside the arm; the same as the file without those joints.
  const std::string wrist = R"(<body name="wrist" pos="0.2 0 0.1" quat="0.8 0.6 0 0">SPHERICAL)" + inertial + "</body>";
  const std::string object = R"(<body name="object" pos="1 0 0">FREE<inertial pos="0 0 0" mass="3" diaginertia="0.1 0.1 0.1"/></body>)";
  const auto with_joints = [&](const std::string& spherical, const std::string& free) {
    std::string body = R"(<body name="a"><joint name="h" axis="0 1 0"/>)" + inertial + wrist + "</body>" + object;
    replace_once(body, "SPHERICAL", spherical);
    replace_once(body, "FREE", free);
    return body;
  };
  const Robot held = load_robot(write("ball.xml", with_joints(R"(<joint name="spherical" type="ball"/>)", R"(<freejoint name="loose"/>)")));
  REQUIRE(held.joint_count() == 1);
  CHECK(held.links[0].file_joint.merged == std::vector<std::string>{"wrist"});
  REQUIRE(held.locked.size() == 2);
  CHECK(held.locked[0].reason == "off the chain: held at its origin");
  check_same_reactions(held, load_robot(write("welded.xml", with_joints("", ""))), true);
  // A ball joint on the chain (here between two hinges) is refused.
  const std::string ball_on_chain = write("ball_chain.xml", R"(<body name="a"><joint name="h" axis="0 0 1"/>)" + inertial +
                                                              R"(<body name="b"><joint name="spherical" type="ball"/>)" + inertial +
                                                              R"(<body name="c"><joint name="h2" axis="0 1 0"/>)" + inertial +
                                                              "</body></body></body>");
  CHECK_THROWS_WITH_AS(load_robot(ball_on_chain), doctest::Contains("joint 'spherical' is floating and on the chain"), InputError);
}
