// The command line end to end: outputs, and each bad input's message, exit code and no output.
#include "support.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <fmt/format.h>

#include <fstream>
#include <iterator>
#include <sys/stat.h>
#include <numbers>

using namespace cfw;
namespace fs = std::filesystem;

namespace {

const std::string kRun = "run --model sevenpoint --objective rms --solver ipopt";

std::string quoted(const fs::path& path) { return "'" + path.string() + "'"; }

// Runs `arguments` with --output into a fresh directory and checks that it failed cleanly.
void check_refused(const std::string& arguments, int exit_code, const std::string& message) {
  const fs::path dir = test::fresh_directory("refused");
  const fs::path output = dir / "result.json";
  const test::CommandResult r = test::run_cli(arguments + " --output " + quoted(output) + " --csv " + quoted(dir / "csv"));
  INFO(arguments << "\n" << r.output);
  CHECK(r.exit_code == exit_code);
  CHECK(r.output.find(message) != std::string::npos);
  CHECK_FALSE(fs::exists(output));
  CHECK_FALSE(fs::exists(dir / "csv" / "original.csv"));
  CHECK_FALSE(fs::exists(dir / "csv" / "reactions.csv"));
  fs::remove_all(dir);
}

std::string puma_with(const std::string& from, const std::string& to) {
  std::ifstream in(test::source_path("data/robots/puma560.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.find(from), from.size(), to);
  return text;
}

}  // namespace

TEST_CASE("cli: the default job reproduces the paper and writes the documented JSON") {
  const fs::path dir = test::fresh_directory("cli_run");
  const test::CommandResult r = test::run_cli(kRun + " --output " + quoted(dir / "result.json") + " --csv " + quoted(dir / "csv"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("Table 2") != std::string::npos);
  CHECK(r.output.find("Table 3") != std::string::npos);
  CHECK(r.output.find("not realizable") != std::string::npos);
  CHECK(r.output.find("nonnegative=true") != std::string::npos);
  const auto json = test::read_json(dir / "result.json");
  CHECK(json["original"]["objective"].get<double>() == doctest::Approx(476.5806).epsilon(1e-6));
  CHECK(json["optimized"]["objective"].get<double>() < test::kPaperOptimizedZ);
  for (int j = 0; j < 6; ++j) {
    CHECK(json["original"]["rms"]["force"][j].get<double>() == doctest::Approx(test::kPaperForce[j]).epsilon(0.01));
    CHECK(json["original"]["rms"]["moment"][j].get<double>() == doctest::Approx(test::kPaperMoment[j]).epsilon(0.01));
  }
  REQUIRE(json["optimized"]["rms"]["force"].size() == 6);
  REQUIRE(json["optimized"]["rms"]["moment"].size() == 6);
  const auto& links = json["optimized"]["links"];
  REQUIRE(links.size() == 6);
  for (const auto& link : links) {
    CHECK(link["mass"].is_number());
    CHECK(link["com"].size() == 3);
    CHECK(link["inertia_com"].size() == 3);
    CHECK(link["inertia_com"][0].size() == 3);
    CHECK(link["point_masses"].size() == 7);
    CHECK(link["realizable"].is_boolean());
  }
  CHECK(json["solver"]["status"] == "converged");
  CHECK(json["solver"]["iterations"].get<int>() > 0);
  CHECK(json["solver"]["evaluations"].get<int>() > 0);
  CHECK(json["timings"]["solve_seconds"].get<double>() > 0);
  CHECK(json["timings"]["setup_seconds"].get<double>() > 0);
  // Per-sample CSV: a header and 1001 rows of 1 + 6 * 10 columns.
  std::ifstream csv(dir / "csv" / "optimized.csv");
  std::string line, last;
  int rows = 0;
  for (; std::getline(csv, line); ++rows) last = line;
  CHECK(rows == 1002);
  CHECK(std::count(last.begin(), last.end(), ',') == 60);
  fs::remove_all(dir);
}

TEST_CASE("cli: analyze writes the documented JSON") {
  const fs::path dir = test::fresh_directory("cli_analyze");
  const test::CommandResult r = test::run_cli("analyze --output " + quoted(dir / "a.json") + " --csv " + quoted(dir));
  REQUIRE(r.exit_code == 0);
  const auto json = test::read_json(dir / "a.json");
  for (const char* key : {"force", "moment", "moment_constraint", "torque"}) CHECK(json["rms"][key].size() == 6);
  CHECK(json["rms"]["moment"][4].get<double>() == doctest::Approx(0.1116).epsilon(1e-3));
  CHECK(json["rms"]["moment_constraint"][4].get<double>() == doctest::Approx(0.096).epsilon(1e-2));
  CHECK(fs::exists(dir / "reactions.csv"));
  fs::remove_all(dir);
}

TEST_CASE("cli: analyze --mjcf-out, run from the repository root as the README says, regenerates puma560.xml") {
  const fs::path dir = test::fresh_directory("cli_mjcf_out");
  const test::CommandResult r = test::run_shell("cd " + quoted(fs::path(test::source_path(""))) + " && '" + CFW_CLI +
                                                "' analyze --robot data/robots/puma560.yaml --mjcf-out " +
                                                quoted(dir / "puma560.xml") + " 2>&1");
  REQUIRE(r.exit_code == 0);
  std::ifstream written(dir / "puma560.xml"), committed(test::source_path("data/robots/puma560.xml"));
  CHECK(std::string(std::istreambuf_iterator<char>(written), {}) == std::string(std::istreambuf_iterator<char>(committed), {}));
  fs::remove_all(dir);
}

TEST_CASE("cli: plugins lists every plugin with its options") {
  const test::CommandResult r = test::run_cli("plugins");
  REQUIRE(r.exit_code == 0);
  for (const char* text : {"model sevenpoint", "objective rms", "solver ipopt", "solver nlopt", "option nonnegative",
                           "option algorithm", "cfw_solver_ipopt.so"})
    CHECK(r.output.find(text) != std::string::npos);
}

TEST_CASE("cli: a run opens only the plugins it needs; plugins names each file that fails and exits 3") {
  const fs::path dir = test::fresh_directory("cli_loading");
  fs::permissions(dir, fs::perms(0755));
  for (const auto& entry : fs::directory_iterator(std::string(CFW_FIXTURE_DIR) + "/loading"))
    fs::copy_file(entry.path(), dir / entry.path().filename());
  test::write_file(dir / "cfw_solver_junk.so", "junk\n");
  fs::create_symlink(dir / "nothere.so", dir / "cfw_objective_dangling.so");
  const fs::path output = dir / "out" / "r.json";
  fs::create_directories(output.parent_path());
  const test::CommandResult run =
      test::run_cli(kRun + " --quiet --plugin-path " + quoted(dir) + " --output " + quoted(output));
  INFO(run.output);
  CHECK(run.exit_code == 0);
  CHECK(fs::exists(output));

  const test::CommandResult listing = test::run_cli("plugins --plugin-path " + quoted(dir));
  INFO(listing.output);
  CHECK(listing.exit_code == 3);
  for (const std::string file : {"cfw_model_exit.so", "cfw_model_segv.so", "cfw_model_abort.so",
                                 "cfw_model_info_throws.so", "cfw_solver_junk.so", "cfw_objective_dangling.so"})
    CHECK(listing.output.find("failed " + (dir / file).string() + "\n") != std::string::npos);
  CHECK(listing.output.find("solver ipopt 1.0.0") != std::string::npos);
  CHECK(listing.output.find("error: 6 plugin file(s) could not be loaded (listed above)") != std::string::npos);
  const test::CommandResult describe = test::run_cli("describe ipopt --plugin-path " + quoted(dir));
  CHECK(describe.exit_code == 3);
  CHECK(describe.output.find("solver ipopt 1.0.0") != std::string::npos);
  CHECK(describe.output.find("error: " + (dir / "cfw_model_segv.so").string() + ": crashed while loading") !=
        std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("cli: result.json and the report name each plugin's file, version and SHA-256") {
  const fs::path dir = test::fresh_directory("cli_provenance");
  const test::CommandResult r = test::run_cli(kRun + " --quiet --output " + quoted(dir / "r.json"));
  REQUIRE(r.exit_code == 0);
  const nlohmann::json plugins = test::read_json(dir / "r.json")["plugins"];
  REQUIRE(plugins.size() == 3);
  const std::vector<std::string> names{"sevenpoint", "rms", "ipopt"}, kinds{"model", "objective", "solver"};
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string file = plugins[i]["file"];
    CHECK(plugins[i]["kind"] == kinds[i]);
    CHECK(plugins[i]["name"] == names[i]);
    CHECK(file.find("/cfw_" + kinds[i] + "_" + names[i] + ".so") != std::string::npos);
    const std::string sha256 = test::run_shell("sha256sum '" + file + "'").output.substr(0, 64);
    CHECK(plugins[i]["sha256"] == sha256);
    CHECK(r.output.find(fmt::format("plugin      {} {} {}, {}, sha256 {}\n", kinds[i], names[i],
                                    plugins[i]["version"].get<std::string>(), file, sha256)) != std::string::npos);
  }
  fs::remove_all(dir);
}

TEST_CASE("cli: an untrusted plugin file is refused naming it, unless --allow-untrusted-plugins") {
  const fs::path dir = test::fresh_directory("cli_untrusted");
  fs::permissions(dir, fs::perms(0755));  // whatever the umask: only the file is made untrusted
  const fs::path file = dir / "cfw_model_untrusted.so";
  fs::copy_file(std::string(CFW_FIXTURE_DIR) + "/untrusted/cfw_model_untrusted.so", file);
  fs::permissions(file, fs::perms(0775));
  const std::string run = "run --model untrusted --objective rms --solver ipopt --plugin-path " + quoted(dir);
  check_refused(run, 3, file.string() + ": the plugin file is writable by group (mode 0775); refused");
  // Allowed, it loads (and this fixture refuses to parametrise, naming itself).
  check_refused(run + " --allow-untrusted-plugins", 2, "fixture model 'untrusted' was used");
  const test::CommandResult listing = test::run_cli("plugins --plugin-path " + quoted(dir));
  CHECK(listing.exit_code == 3);
  CHECK(listing.output.find("failed " + file.string()) != std::string::npos);
  CHECK(test::run_cli("plugins --allow-untrusted-plugins --plugin-path " + quoted(dir)).exit_code == 0);
  fs::remove_all(dir);
}

TEST_CASE("cli: each bad input gets a clear error, a documented exit code and no output") {
  const fs::path dir = test::fresh_directory("cli_inputs");
  const auto robot_file = [&](const std::string& name, const std::string& text) {
    test::write_file(dir / name, text);
    return quoted(dir / name);
  };
  SUBCASE("plugins") {
    check_refused("run --model sevenpoint --objective rms --solver snopt", 3, "unknown solver 'snopt'; available: ipopt, nlopt");
    const std::string fixtures = CFW_FIXTURE_DIR;
    check_refused("run --model wrong_api --objective rms --solver ipopt --plugin-path " + fixtures + "/wrong_api", 3,
                  "cfw_model_wrong_api.so: plugin API version 5, but this cfw has API version 4");
    check_refused("run --model no_descriptor --objective rms --solver ipopt --plugin-path " + fixtures + "/no_descriptor",
                  3, "cfw_model_no_descriptor.so: not a cfw plugin");
    check_refused("run --model sevenpoint --objective rms --solver fakeipopt --plugin-path " + fixtures + "/spoof", 3,
                  "cfw_solver_fakeipopt.so: declares solver 'ipopt' but its file name says solver 'fakeipopt'");
    for (const auto& [fault, message] : {std::pair{"exit", "cfw_model_exit.so: ended the process while loading"},
                                         std::pair{"segv", "cfw_model_segv.so: crashed while loading (signal 11"},
                                         std::pair{"abort", "cfw_model_abort.so: crashed while loading (signal 6"}})
      check_refused(fmt::format("run --model {} --objective rms --solver ipopt --plugin-path {}/loading", fault, fixtures),
                    3, message);
    check_refused("run --model info_throws --objective rms --solver ipopt --plugin-path " + fixtures + "/loading", 3,
                  "cfw_model_info_throws.so: info() threw an exception not derived from std::exception");
    check_refused(kRun + " --plugin-path " + quoted(dir / "nothere"), 2, "nothere: no such directory");
  }
  SUBCASE("robot files") {
    check_refused(kRun + " --robot " + robot_file("bad.yaml", "links: [\n"), 2, "bad.yaml:2: malformed YAML");
    check_refused(kRun + " --robot " + robot_file("mass.yaml", puma_with("mass: 15.761", "mass: 0")), 2,
                  "mass.yaml:27: links[1].mass: must be positive, got 0");
    check_refused(kRun + " --robot " + robot_file("tri.yaml", puma_with("zz: 8.2672", "zz: 9.2672")), 2,
                  "tri.yaml:29: links[1].inertia: link 'link2' is not realizable: principal moments violate the "
                  "triangle inequality");
    check_refused(kRun + " --robot " + robot_file("nan.yaml", puma_with("b: 0.149", "b: .nan")), 2,
                  "nan.yaml:24: links[1].b: must be finite, got '.nan'");
    check_refused(kRun + " --robot " + quoted(dir / "missing.yaml"), 2, "missing.yaml: cannot open robot file");
  }
  SUBCASE("trajectory files") {
    check_refused(kRun + " --trajectory " + robot_file("t.csv", "0,0,0,0,0,0,0\n1,0,0,0,0,0,0\n0.5,0,0,0,0,0,0\n"), 2,
                  "t.csv:3: time must increase strictly (0.5 after 1)");
    check_refused("analyze --trajectory " + robot_file("c.csv", "0,0,0\n"), 2, "c.csv:1: expected 7 columns");
    check_refused("analyze --trajectory " + robot_file("n.csv", "0,0,0,0,0,0,0\n1,0,0,inf,0,0,0\n"), 2,
                  "n.csv:2: column 4: value must be finite, got 'inf'");
  }
  SUBCASE("options") {
    check_refused(kRun + " --model-opt mass_min_factor=6", 2, "model sevenpoint: option mass_max_factor (5) must be >= mass_min_factor (6)");
    check_refused(kRun + " --model-opt nonnegativ=true", 2, "did you mean 'nonnegative'?");
    check_refused(kRun + " --objective-opt force_weight=nan", 2, "option force_weight=nan is invalid");
    check_refused(kRun + " --solver-opt ipopt.tool=1", 2, "ipopt.tool");
    check_refused(kRun + " --solver-opt tol", 2, "--solver-opt: 'tol' is not of the form key=value");
    check_refused("run --model sevenpoint --objective rms", 2, "--solver is required");
  }
  SUBCASE("a solver that does not converge") {
    check_refused(kRun + " --solver-opt max_iter=2", 4, "did not converge (iteration_limit); best point found");
  }
  fs::remove_all(dir);
}

TEST_CASE("cli: --time-limit takes every positive value up to inf (huge: no limit) and refuses nan and non-positive") {
  // 1e10..1e18 overflowed chrono's nanoseconds into an instant limit (exit 4), 1e19 and more made
  // the watchdog spin at 100 % CPU, and nan was taken as no limit.
  for (const std::string limit : {"1e10", "1e19", "1e300", "inf"}) {
    const fs::path dir = test::fresh_directory("time_limit");
    const test::CommandResult r = test::run_cli(kRun + " --quiet --time-limit " + limit + " --output " + quoted(dir / "r.json"));
    INFO(limit << "\n" << r.output);
    CHECK(r.exit_code == 0);
    CHECK(fs::exists(dir / "r.json"));
    fs::remove_all(dir);
  }
  check_refused(kRun + " --time-limit nan", 2, "--time-limit: expected a number, got 'nan' (not a number)");
  check_refused(kRun + " --time-limit 0", 2, "--time-limit: must be > 0, got 0");
  check_refused(kRun + " --time-limit -1", 2, "--time-limit: must be > 0, got -1");
}

TEST_CASE("cli: run refuses inputs whose reactions overflow at load, naming the field, not the objective plugin") {
  const fs::path dir = test::fresh_directory("cli_overflow");
  test::write_file(dir / "heavy.yaml", puma_with("gravity: [0, 0, -9.81]", "gravity: [0, 0, -1e300]"));
  check_refused(kRun + " --robot " + quoted(dir / "heavy.yaml"), 2,
                (dir / "heavy.yaml").string() + ": gravity (0 0 -1e+300) m/s^2: the joint reactions at t = 0 s (sample 1) "
                "are too large for doubles");
  // Finite squares still pass, and the report prints them short (a 4-decimal 3.75e151 was 152 digits).
  test::write_file(dir / "large.yaml", puma_with("gravity: [0, 0, -9.81]", "gravity: [0, 0, -1e150]"));
  const test::CommandResult large = test::run_cli("analyze --robot " + quoted(dir / "large.yaml"));
  INFO(large.output);
  CHECK(large.exit_code == 0);
  CHECK(large.output.find("     1  3.7504e+151") != std::string::npos);
  CHECK(large.output.find("0000000000") == std::string::npos);
  test::write_file(dir / "fast.yaml", "type: cycloidal\nperiod: 1e-100\n");
  check_refused(kRun + " --trajectory " + quoted(dir / "fast.yaml"), 2,
                (dir / "fast.yaml").string() + ": the motion (velocities up to 6.2e+95, accelerations up to 1.24e+199 in "
                "joint units): the joint reactions at t = 1.0000000000000001e-103 s (sample 2) are too large for doubles");
  fs::remove_all(dir);
}

TEST_CASE("cli: a directory, a FIFO or a device as an input file is refused at once, naming it") {
  const fs::path dir = test::fresh_directory("cli_not_files");
  const fs::path fifo = dir / "fifo.yaml";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);  // opened without O_NONBLOCK, it waited for a writer forever
  check_refused("analyze --robot " + quoted(fifo), 2, fifo.string() + ": is not a regular file (a device, FIFO or socket)");
  check_refused("analyze --robot /dev/zero", 2, "/dev/zero: is not a regular file (a device, FIFO or socket); expected a "
                "robot file");
  check_refused("analyze --robot " + quoted(dir), 2, dir.string() + ": is a directory; expected a robot file");
  check_refused("analyze --trajectory " + quoted(dir), 2, dir.string() + ": is a directory; expected a trajectory file");
  check_refused("run --model cloud --model-opt points=/dev/zero --objective rms --solver ipopt", 2,
                "model cloud: /dev/zero: is not a regular file");
  fs::remove_all(dir);
}

TEST_CASE("cli: a task set is reported task by task, and its RMS is over the duty cycle") {
  const fs::path dir = test::fresh_directory("tasks_cli");
  const test::CommandResult r = test::run_cli("analyze --trajectory " + quoted(fs::path(test::source_path("data/trajectories/shift.yaml"))) +
                                              " --output " + quoted(dir / "analysis.json"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("task quintic         1001 samples over 10 s, share 0.75") != std::string::npos);
  const nlohmann::json json = test::read_json(dir / "analysis.json");
  REQUIRE(json["trajectory"]["tasks"].size() == 2);
  CHECK(json["trajectory"]["tasks"][1]["name"] == "via");
  CHECK(json["trajectory"]["tasks"][1]["first"] == 1001);
  // sqrt(0.75 MS_quintic + 0.25 MS_via) per joint, from each task analysed alone.
  const auto alone = [&](const std::string& name) {
    const fs::path out = dir / (name + ".json");
    REQUIRE(test::run_cli("analyze --trajectory " + quoted(fs::path(test::source_path("data/trajectories/" + name + ".yaml"))) +
                          " --output " + quoted(out)).exit_code == 0);
    return test::read_json(out)["rms"]["moment"];
  };
  const nlohmann::json quintic = alone("quintic"), via = alone("via");
  for (std::size_t j = 0; j < 6; ++j) {
    const double a = quintic[j].get<double>(), b = via[j].get<double>();
    CHECK(json["rms"]["moment"][j].get<double>() == doctest::Approx(std::sqrt(0.75 * a * a + 0.25 * b * b)).epsilon(1e-12));
  }
}

TEST_CASE("cli: a command other than bench, started by an MPI launcher with 2 processes, is refused (it would run twice)") {
  for (const char* launcher : {"OMPI_COMM_WORLD_SIZE=2", "PMI_SIZE=2"}) {
    const cfw::test::CommandResult r = cfw::test::run_cli("run --model sevenpoint --objective rms --solver ipopt", launcher);
    INFO(launcher << "\n" << r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("error: cfw run was started by mpirun with 2 processes and would run 2 times: only cfw bench "
                        "divides its work over MPI ranks; run cfw run without mpirun") != std::string::npos);
  }
  CHECK(cfw::test::run_cli("analyze", "OMPI_COMM_WORLD_SIZE=1").exit_code == 0);  // one process runs once
}

TEST_CASE("cli: a URDF tree with --tip: the joint table, the locked joints and the limit warnings in text and JSON") {
  const fs::path dir = test::fresh_directory("cli_tree");
  const std::string bravo = quoted(fs::path(test::source_path("tests/data/example-robot-data/bravo7_gripper.urdf")));
  const test::CommandResult r = test::run_cli("analyze --robot " + bravo + " --tip link7 --lock bravo_finger1_joint=0.5 --output " +
                                              quoted(dir / "analysis.json"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("     2  joint2               link3                revolute    0 1 0                         0        "
                      "3.5        0.5  -") != std::string::npos);
  CHECK(r.output.find("link7                continuous  0 0 1                         -          -          -  "
                      "force_torque_sensor, bravo_finger_jaws_base_link, bravo_finger1_link, bravo_finger2_link, "
                      "grasping_poing") != std::string::npos);
  CHECK(r.output.find("locked  bravo_finger1_joint = 0.5 (--lock)") != std::string::npos);
  CHECK(r.output.find("locked  bravo_finger2_joint = 0 (default: 0 clamped into its limits)") != std::string::npos);
  // The default motion (0 -> pi in 10 s) peaks at 0.628 rad/s; joints 2, 3 and 5 allow 0.5.
  const std::string warning = "warning: trajectory <built-in eq. (28): 0 -> 180 deg, T = 10 s, 1001 samples>: joint 2 "
                              "('joint2') exceeds its velocity limit 0.5 rad/s: 0.500411 at sample 352 (t = 3.51 s)";
  CHECK(r.output.find(warning) != std::string::npos);
  const auto json = test::read_json(dir / "analysis.json");
  const auto& table = json["robot"]["joint_table"];
  REQUIRE(table.size() == 6);
  CHECK(table[1]["name"] == "joint2");
  CHECK(table[1]["type"] == "revolute");
  CHECK(table[1]["axis"] == nlohmann::json::array({0.0, 1.0, 0.0}));
  CHECK(table[1]["upper"] == 3.5);
  CHECK(table[1]["velocity"] == 0.5);
  CHECK(table[0]["lower"].is_null());
  CHECK(table[5]["merged_links"].size() == 5);
  REQUIRE(json["robot"]["locked_joints"].size() == 2);
  CHECK(json["robot"]["locked_joints"][0]["value"] == 0.5);
  REQUIRE(json["warnings"].size() == 3);
  CHECK(json["warnings"][0] == warning.substr(9));

  SUBCASE("--strict-limits makes the warning an error, and nothing is written") {
    check_refused("analyze --robot " + bravo + " --tip link7 --strict-limits", 2,
                  "error: trajectory <built-in eq. (28): 0 -> 180 deg, T = 10 s, 1001 samples> (--strict-limits): joint 2 "
                  "('joint2') exceeds its velocity limit 0.5 rad/s");
  }
  SUBCASE("a CSV trajectory may name its columns by joint name, in any order") {
    std::string named = "time,joint6,joint5,joint4,joint3,joint2,joint1\n", plain;
    for (int s = 0; s < 5; ++s) {
      named += fmt::format("{},{},{},{},{},{},{}\n", s, 0.06 * s, 0.05 * s, 0.04 * s, 0.03 * s, 0.02 * s, 0.01 * s);
      plain += fmt::format("{},{},{},{},{},{},{}\n", s, 0.01 * s, 0.02 * s, 0.03 * s, 0.04 * s, 0.05 * s, 0.06 * s);
    }
    test::write_file(dir / "named.csv", named);
    test::write_file(dir / "plain.csv", plain);
    const auto analyze = [&](const std::string& csv) {
      const test::CommandResult a = test::run_cli("analyze --robot " + bravo + " --tip link7 --trajectory " +
                                                  quoted(dir / csv) + " --output " + quoted(dir / (csv + ".json")));
      INFO(a.output);
      REQUIRE(a.exit_code == 0);
      return test::read_json(dir / (csv + ".json"))["rms"];
    };
    CHECK(analyze("named.csv") == analyze("plain.csv"));
  }
}

TEST_CASE("cli: the default trajectory of a robot with joint limits moves within them") {
  const fs::path dir = test::fresh_directory("cli_limits");
  // --geometry none: the Jaco's meshes are not in the repository.
  const test::CommandResult r = test::run_cli("analyze --strict-limits --geometry none --robot " +
                                              quoted(fs::path(test::source_path("tests/data/example-robot-data/kinova.urdf"))) +
                                              " --csv " + quoted(dir / "csv"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("<built-in eq. (28) within the joint limits: T = 10 s, 1001 samples>") != std::string::npos);
  CHECK(r.output.find("warning") == std::string::npos);
  // Without the limits' rule, joint 2 (0.82..5.46 rad) would start at 0.
  const Robot jaco = load_robot(test::source_path("tests/data/example-robot-data/kinova.urdf"));
  const Trajectory t = default_trajectory(jaco);
  CHECK(t.q(0, 1) == jaco.links[1].file_joint.limits.lower);
  CHECK(t.q(1000, 1) == doctest::Approx(jaco.links[1].file_joint.limits.lower + std::numbers::pi).epsilon(1e-15));
  CHECK(joint_limit_violations(jaco, default_trajectory(6)).size() == 3);
  // The PUMA (no limits) keeps the paper's motion.
  const Trajectory puma = default_trajectory(default_robot());
  CHECK(puma.source == default_trajectory(6).source);
  CHECK(puma.q == default_trajectory(6).q);
}

TEST_CASE("cli: analyze reports each link's geometry and whether its inertia fits, in text and JSON") {
  const fs::path dir = test::fresh_directory("cli_geometry");
  const std::string bravo = quoted(fs::path(test::source_path("tests/data/example-robot-data/bravo7_no_ee.urdf")));
  const test::CommandResult r = test::run_cli("analyze --robot " + bravo + " --output " + quoted(dir / "analysis.json"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("Link geometry (in each link frame)") != std::string::npos);
  CHECK(r.output.find("  link2: 1 shape (collision), volume 0.0008567 m^3") != std::string::npos);
  CHECK(r.output.find("RS2-217_convex_hull.stl (") != std::string::npos);
  const nlohmann::json geometry = test::read_json(dir / "analysis.json")["geometry"];
  REQUIRE(geometry.size() == 6);
  for (const nlohmann::json& link : geometry) {
    INFO(link.dump());
    CHECK(link["origin"] == "collision");
    CHECK(link["volume"].get<double>() > 0);
    const std::string verdict = link["inertia_fit"]["verdict"];
    CHECK((verdict == "fits" || verdict == "undecided" || verdict == "cannot fit (outside the bounding ellipsoid)"));
  }
  // The file's link2: 1.55 kg whose inertia about the COM puts its mass 0.094 m (RMS) from the COM,
  // in a hull of about 0.14 x 0.09 x 0.12 m.
  CHECK(geometry[0]["link"] == "link2");
  CHECK(geometry[0]["inertia_fit"]["verdict"] == "cannot fit (outside the bounding ellipsoid)");
  // --geometry none: no geometry section; --geometry visual: the visual meshes are not shipped.
  const test::CommandResult none = test::run_cli("analyze --geometry none --robot " + bravo);
  CHECK(none.exit_code == 0);
  CHECK(none.output.find("Link geometry") == std::string::npos);
  const test::CommandResult visual = test::run_cli("analyze --geometry visual --robot " + bravo);
  CHECK(visual.exit_code == 2);
  CHECK(visual.output.find("link 'link2': mesh 'package://example-robot-data/robots/bravo7_description/meshes/RS2-217.stl' "
                           "not found; tried: ") != std::string::npos);
}
