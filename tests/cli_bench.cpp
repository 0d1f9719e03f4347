// cfw bench end to end: the table, JSON and CSV of a small case file against cfw run, the gaps,
// the performance-profile figures, independence of the job count, the default case set, and
// every documented error with its exit code and no output.
#include "support.hpp"

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <cstdint>
#include <fstream>
#include <set>
#include <sstream>

using namespace cfw;
namespace fs = std::filesystem;

namespace {

std::string quoted(const fs::path& path) {
  std::string out = "'";  // (not "'" + ...: GCC 12 warns wrongly, -Wrestrict)
  out += path.string();
  return out += "'";
}

// Two cases x two solvers: the paper's problem, signed and realizable.
const std::string kSmall = R"(# a small case file
repetitions: 2
solvers: [ipopt, "nlopt:slsqp"]
cases:
  - name: puma-signed
    robot: default
    model: sevenpoint
    objective: rms
  - name: puma-nonnegative
    model: sevenpoint
    model_options: {nonnegative: true}
    objective: rms
)";

// The same problem as `cfw run` solves it: its optimized objective.
double run_objective(const fs::path& dir, const std::string& model_options, const std::string& solver) {
  const fs::path output = dir / "run.json";
  const std::string solver_arguments =
      solver == "ipopt" ? "--solver ipopt" : "--solver nlopt --solver-opt algorithm=" + solver.substr(solver.find(':') + 1);
  const test::CommandResult r = test::run_cli("run --model sevenpoint --objective rms " + model_options + " " +
                                              solver_arguments + " --output " + quoted(output));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  return test::read_json(output)["optimized"]["objective"].get<double>();
}

// The JSON without what depends on timing: wall times, time ratios and profile, the run's set-up.
nlohmann::json without_timings(nlohmann::json document) {
  document.erase("run");
  for (auto& row : document["results"]) {
    row.erase("seconds");
    row.erase("setup_seconds");
    row["ratio"].erase("time");
  }
  for (auto& solver : document["profile"]["solvers"]) solver.erase("time");
  return document;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::stringstream stream(line);
    for (std::string field; std::getline(stream, field, ',');) fields.push_back(field);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    rows.push_back(fields);
  }
  return rows;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Width and height from a PNG's IHDR chunk (after checking the signature and the IEND chunk).
std::pair<long, long> png_size(const fs::path& path) {
  const std::string bytes = read_file(path);
  REQUIRE_MESSAGE(bytes.size() > 33, path);
  REQUIRE(bytes.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) == 0);
  REQUIRE(bytes.compare(12, 4, "IHDR") == 0);
  REQUIRE(bytes.compare(bytes.size() - 8, 4, "IEND") == 0);
  const auto word = [&](std::size_t at) {
    std::uint32_t value = 0;
    for (std::size_t i = 0; i < 4; ++i) value = value << 8 | static_cast<unsigned char>(bytes[at + i]);
    return static_cast<long>(value);
  };
  return {word(16), word(20)};
}

}  // namespace

TEST_CASE("bench: a small case file gives the table, JSON and CSV; objectives as cfw run, gaps to the best") {
  const fs::path dir = test::fresh_directory("bench_small");
  test::write_file(dir / "small.yaml", kSmall);
  const test::CommandResult r =
      test::run_cli("bench " + quoted(dir / "small.yaml") + " --jobs 2 --output " + quoted(dir / "j2.json") + " --csv " +
                    quoted(dir / "j2.csv") + " --plot " + quoted(dir / "fig") + " --plot-size 800x600");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  // The table: a header, one row per case and solver, and the profile summary.
  for (const char* text : {"cfw bench: 2 cases x 2 solvers, 2 repetitions each", "objective", "gap", "time (ms)",
                           "Performance profile over 2 cases", "rho(1)", "profile_time.png"})
    CHECK_MESSAGE(r.output.find(text) != std::string::npos, text);
  CHECK(r.output.find("done, last") == std::string::npos);  // no progress display when not a terminal
  std::istringstream lines(r.output);
  int rows = 0;
  for (std::string line; std::getline(lines, line);)
    rows += (line.rfind("puma-signed ", 0) == 0 || line.rfind("puma-nonnegative ", 0) == 0) &&
            line.find("converged") != std::string::npos;
  CHECK(rows == 4);

  const nlohmann::json json = test::read_json(dir / "j2.json");
  CHECK(json["schema"] == "cfw-bench/1");
  CHECK(json["repetitions"] == 2);
  REQUIRE(json["cases"].size() == 2);
  REQUIRE(json["results"].size() == 4);
  const std::vector<std::string> cases{"puma-signed", "puma-signed", "puma-nonnegative", "puma-nonnegative"};
  const std::vector<std::string> solvers{"ipopt", "nlopt:slsqp", "ipopt", "nlopt:slsqp"};
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& row = json["results"][i];
    CHECK(row["case"] == cases[i]);
    CHECK(row["solver"] == solvers[i]);
    CHECK(row["status"] == "converged");
    CHECK(row["converged"] == true);
    CHECK(row["seconds"]["all"].size() == 2);
    CHECK(row["seconds"]["min"].get<double>() <= row["seconds"]["median"].get<double>());
    CHECK(row["seconds"]["median"].get<double>() <= row["seconds"]["max"].get<double>());
    CHECK(row["evaluations"].get<long>() > 0);
    CHECK(row["iterations"].get<long>() > 0);
    // What cfw run gives for the same problem.
    const double expected = run_objective(dir, i < 2 ? "" : "--model-opt nonnegative=true", solvers[i]);
    CHECK(std::abs(row["objective"].get<double>() - expected) <= 1e-9 * std::abs(expected));
  }
  CHECK(json["results"][1]["options"]["algorithm"] == "slsqp");
  // Gaps: 0 for the best of each case, (z - best) / |best| for the other.
  for (std::size_t c = 0; c < 2; ++c) {
    const auto& a = json["results"][2 * c];
    const auto& b = json["results"][2 * c + 1];
    const double za = a["objective"].get<double>(), zb = b["objective"].get<double>();
    const double best = std::min(za, zb);
    CHECK(json["cases"][c]["best_objective"].get<double>() == best);
    CHECK(json["cases"][c]["best_solver"] == (za <= zb ? a["solver"] : b["solver"]));
    CHECK(json["cases"][c]["original_objective"].get<double>() > best);
    for (const auto* row : {&a, &b}) {
      const double z = (*row)["objective"].get<double>();
      if (z == best)
        CHECK((*row)["gap"].get<double>() == 0);
      else
        CHECK((*row)["gap"].get<double>() == doctest::Approx((z - best) / std::abs(best)).epsilon(1e-12));
      CHECK((*row)["gap"].get<double>() >= 0);
      CHECK((*row)["gap"].get<double>() < 1e-7);  // the two agree to 3e-9 (README)
      CHECK((*row)["solved"] == true);
    }
  }
  CHECK(json["cases"][0]["best_objective"].get<double>() < test::kPaperOptimizedZ);
  // The profile: every solver solved both cases; the fewest evaluations give ratio 1.
  REQUIRE(json["profile"]["solvers"].size() == 2);
  for (const auto& solver : json["profile"]["solvers"]) {
    CHECK(solver["solved"] == 2);
    CHECK(solver["evaluations"].back()[1].get<double>() == 1.0);
    CHECK(solver["evaluations"][0][0].get<double>() == 1.0);
  }
  for (std::size_t c = 0; c < 2; ++c) {
    const double ea = json["results"][2 * c]["evaluations"].get<double>();
    const double eb = json["results"][2 * c + 1]["evaluations"].get<double>();
    CHECK(json["results"][2 * c]["ratio"]["evaluations"].get<double>() == doctest::Approx(ea / std::min(ea, eb)));
    CHECK(json["results"][2 * c + 1]["ratio"]["evaluations"].get<double>() == doctest::Approx(eb / std::min(ea, eb)));
  }

  // The CSV: the documented header and one row per result, as the JSON.
  const auto csv = read_csv(dir / "j2.csv");
  REQUIRE(csv.size() == 5);
  const std::vector<std::string> header{"case", "solver", "status", "converged", "solved", "objective", "gap",
                                        "original_objective", "constraint_violation", "iterations", "evaluations",
                                        "gradient_evaluations", "hessian_evaluations", "seconds_median", "seconds_min",
                                        "seconds_max", "seconds_q1", "seconds_q3", "setup_seconds_median",
                                        "ratio_time", "ratio_evaluations"};
  CHECK(csv[0] == header);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& row = csv[i + 1];
    const auto& j = json["results"][i];
    REQUIRE(row.size() == header.size());
    CHECK(row[0] == j["case"].get<std::string>());
    CHECK(row[1] == j["solver"].get<std::string>());
    CHECK(row[2] == j["status"].get<std::string>());
    CHECK(row[3] == "true");
    CHECK(row[4] == "true");
    CHECK(std::stod(row[5]) == j["objective"].get<double>());
    CHECK(std::stod(row[6]) == j["gap"].get<double>());
    CHECK(std::stol(row[9]) == j["iterations"].get<long>());
    CHECK(std::stol(row[10]) == j["evaluations"].get<long>());
    CHECK(std::stod(row[13]) == j["seconds"]["median"].get<double>());
    CHECK(std::stod(row[20]) == j["ratio"]["evaluations"].get<double>());
  }

  // The figures, each a whole PNG or SVG of the requested size; no temporary left.
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir / "fig")) names.insert(entry.path().filename().string());
  CHECK(names == std::set<std::string>{"profile_time.png", "profile_evaluations.png", "profile_time.svg",
                                       "profile_evaluations.svg"});
  for (const char* name : {"profile_time.png", "profile_evaluations.png"})
    CHECK(png_size(dir / "fig" / name) == std::pair<long, long>(800, 600));
  for (const char* name : {"profile_time.svg", "profile_evaluations.svg"}) {
    const std::string svg = read_file(dir / "fig" / name);
    CHECK(svg.find("width=\"800\" height=\"600\"") != std::string::npos);
    CHECK(svg.find("nlopt:slsqp") != std::string::npos);  // the legend
    CHECK(svg.rfind("</svg>") != std::string::npos);
  }

  SUBCASE("the results do not depend on the job count") {
    const test::CommandResult one = test::run_cli("bench " + quoted(dir / "small.yaml") + " --jobs 1 --output " +
                                                  quoted(dir / "j1.json") + " --csv " + quoted(dir / "j1.csv"));
    INFO(one.output);
    REQUIRE(one.exit_code == 0);
    const nlohmann::json j1 = test::read_json(dir / "j1.json");
    CHECK(j1["run"]["threads_per_rank"] == 1);
    CHECK(json["run"]["threads_per_rank"] == 2);
    CHECK(without_timings(j1) == without_timings(json));
    const auto csv1 = read_csv(dir / "j1.csv");
    REQUIRE(csv1.size() == csv.size());
    for (std::size_t i = 0; i < csv.size(); ++i)
      for (std::size_t c = 0; c < header.size(); ++c)
        if (header[c].find("seconds") == std::string::npos && header[c] != "ratio_time") CHECK(csv1[i][c] == csv[i][c]);
  }
  SUBCASE("a solver that does not converge, or misses the tolerance, fails in the profile") {
    const test::CommandResult limited =
        test::run_cli("bench " + quoted(dir / "small.yaml") +
                      " --repetitions 1 --solver-opt nlopt:slsqp:maxeval=5 --output " + quoted(dir / "limited.json"));
    INFO(limited.output);
    REQUIRE(limited.exit_code == 0);  // a result, not an error
    const nlohmann::json l = test::read_json(dir / "limited.json");
    CHECK(l["repetitions"] == 1);
    CHECK(l["results"][1]["status"] == "iteration_limit");
    CHECK(l["results"][1]["options"]["maxeval"] == "5");
    CHECK(l["results"][1]["solved"] == false);
    CHECK(l["results"][1]["ratio"]["evaluations"].is_null());
    CHECK(l["results"][0]["solved"] == true);
    CHECK(l["profile"]["solvers"][1]["solved"] == 0);
    CHECK(l["profile"]["solvers"][1]["evaluations"].back()[1].get<double>() == 0);

    const test::CommandResult strict = test::run_cli("bench " + quoted(dir / "small.yaml") +
                                                     " --repetitions 1 --tolerance 1e-13 --output " + quoted(dir / "strict.json"));
    REQUIRE(strict.exit_code == 0);
    const nlohmann::json s = test::read_json(dir / "strict.json");
    CHECK(s["tolerance"].get<double>() == 1e-13);
    for (const auto& row : s["results"]) CHECK(row["solved"] == (row["gap"].get<double>() <= 1e-13));
    CHECK(s["profile"]["solvers"][0]["solved"].get<long>() + s["profile"]["solvers"][1]["solved"].get<long>() == 2);
  }
  fs::remove_all(dir);
}

TEST_CASE("bench: the default case set is valid and ipopt solves every case") {
  const fs::path dir = test::fresh_directory("bench_default");
  const test::CommandResult r =
      test::run_cli("bench --solvers ipopt --repetitions 1 --quiet --output " + quoted(dir / "default.json"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json json = test::read_json(dir / "default.json");
  CHECK(json["case_file"].get<std::string>().find("bench/cases/default.yaml") != std::string::npos);
  CHECK(json["cases"].size() >= 10);
  std::set<std::string> robots, objectives, models;
  for (const auto& c : json["cases"]) {
    robots.insert(fs::path(c["robot"]["source"].get<std::string>()).filename().string());
    objectives.insert(c["objective"]["name"].get<std::string>());
    models.insert(c["model"]["name"].get<std::string>());
  }
  for (const char* robot : {"ur5.yaml", "kr16_2.yaml", "planar2r.yaml", "puma560.urdf"}) CHECK(robots.count(robot) == 1);
  CHECK(objectives.count("rms") == 1);
  CHECK(models.count("sevenpoint") == 1);
  for (const auto& row : json["results"]) {
    INFO(row["case"]);
    CHECK(row["status"] == "converged");
    CHECK(row["solved"] == true);
  }
  CHECK(json["results"][0]["case"] == "puma-paper");
  CHECK(json["results"][0]["objective"].get<double>() == doctest::Approx(394.597114).epsilon(1e-8));
  CHECK(json["results"][1]["case"] == "puma-paper-nonnegative");
  CHECK(json["results"][1]["objective"].get<double>() == doctest::Approx(411.346535).epsilon(1e-8));
  fs::remove_all(dir);
}

TEST_CASE("bench: each bad case file or option names file, line and field, with its exit code and no output") {
  const fs::path dir = test::fresh_directory("bench_refused");
  const auto refused = [&](const std::string& text, const std::string& extra, int exit_code, const std::string& message) {
    test::write_file(dir / "bad.yaml", text);
    const test::CommandResult r =
        test::run_cli("bench " + quoted(dir / "bad.yaml") + " --repetitions 1 " + extra + " --output " +
                      quoted(dir / "out.json") + " --csv " + quoted(dir / "out.csv") + " --plot " + quoted(dir / "fig"));
    INFO(text << extra << "\n" << r.output);
    CHECK(r.exit_code == exit_code);
    CHECK(r.output.find(message) != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "out.json"));
    CHECK_FALSE(fs::exists(dir / "out.csv"));
    CHECK_FALSE(fs::exists(dir / "fig"));
  };
  const std::string bad = (dir / "bad.yaml").string();
  const std::string one_case = "cases:\n  - name: a\n    model: sevenpoint\n    objective: rms\n";
  SUBCASE("fields") {
    refused("cases:\n  - name: a\n    model: sevenpoint\n    objective: rms\n    modle_options: {}\n", "", 2,
            bad + ":5: cases[0].modle_options: unknown field (did you mean 'model_options'?)");
    refused("solver: [ipopt]\n" + one_case, "", 2, bad + ":1: solver: unknown field (did you mean 'solvers'?)");
    refused("cases:\n  - name: a\n    objective: rms\n", "", 2, bad + ":2: cases[0].model: missing required field");
    refused("repetitions: 3\n", "", 2, bad + ":1: cases: missing required field");
    refused("cases: []\n", "", 2, bad + ":1: cases: expected a list of at least one case");
    refused(one_case + "  - name: a\n    model: sevenpoint\n    objective: rms\n", "", 2,
            bad + ":5: cases[1].name: case 'a' is defined twice");
    refused("cases:\n  - name: 'a b'\n    model: sevenpoint\n    objective: rms\n", "", 2,
            bad + ":2: cases[0].name: 'a b' is not a case name");
    refused("cases:\n  - name: a\n    robot: nowhere.yaml\n    model: sevenpoint\n    objective: rms\n", "", 2,
            bad + ":3: cases[0].robot: no such file '" + (dir / "nowhere.yaml").string() + "'");
    refused("cases: [\n", "", 2, bad + ":2: malformed YAML");
    const test::CommandResult missing = test::run_cli("bench " + quoted(dir / "missing.yaml") + " --output " +
                                                      quoted(dir / "out.json"));
    CHECK(missing.exit_code == 2);
    CHECK(missing.output.find((dir / "missing.yaml").string() + ": cannot open case file") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "out.json"));
  }
  SUBCASE("time limit") {
    const std::string expected = bad + ":5: cases[0].time_limit: expected a number of seconds > 0 (.inf: no limit), got ";
    refused(one_case + "    time_limit: 0\n", "", 2, expected + "'0'");
    refused(one_case + "    time_limit: -1\n", "", 2, expected + "'-1'");
    refused(one_case + "    time_limit: .nan\n", "", 2, expected + "'.nan'");
    refused(one_case + "    time_limit: soon\n", "", 2, expected + "'soon'");
  }
  SUBCASE("a NaN --tolerance is refused, not the default") {
    refused(one_case, "--tolerance nan", 2, "--tolerance: expected a number, got 'nan' (not a number)");
    refused(one_case, "--tolerance -1", 2, "--tolerance: must be >= 0, got -1");
  }
  SUBCASE("overflowing reactions are caught at input, naming the field") {
    test::write_file(dir / "heavy.yaml", "gravity: [0, 0, -1e300]\nlinks:\n  - {a: 0.5, b: 0.1, alpha: 90, mass: 2, "
                                          "com: [-0.25, 0, 0], inertia: {xx: 0.01, yy: 0.05, zz: 0.05}}\n");
    refused("cases:\n  - name: a\n    robot: heavy.yaml\n    model: sevenpoint\n    objective: rms\n", "", 2,
            (dir / "heavy.yaml").string() + ": gravity (0 0 -1e+300) m/s^2: the joint reactions at t = 0 s (sample 1) "
            "are too large for doubles");
  }
  SUBCASE("a duplicate key, a directory and a device are refused") {
    refused("cases:\n  - name: a\n    model: sevenpoint\n    model_options: {}\n    objective: rms\n"
            "    model_options: {nonnegative: true}\n",
            "", 2, bad + ":6: cases[0].model_options: duplicate key 'model_options' (first given at line 4)");
    for (const std::string input : {dir.string(), std::string("/dev/zero")}) {
      const test::CommandResult r = test::run_cli("bench " + quoted(fs::path(input)) + " --output " + quoted(dir / "out.json"));
      INFO(r.output);
      CHECK(r.exit_code == 2);
      CHECK(r.output.find(input + (input == "/dev/zero" ? ": is not a regular file" : ": is a directory")) !=
            std::string::npos);
      CHECK_FALSE(fs::exists(dir / "out.json"));
    }
  }
  SUBCASE("repetitions and tolerance") {
    refused("repetitions: 0\n" + one_case, "", 2, bad + ":1: repetitions: expected a whole number of at least 1, got '0'");
    refused("repetitions: many\n" + one_case, "", 2, bad + ":1: repetitions: expected a whole number of at least 1, got 'many'");
    refused("repetitions: 2.5\n" + one_case, "", 2, bad + ":1: repetitions: expected a whole number of at least 1, got '2.5'");
    refused("tolerance: -1\n" + one_case, "", 2, bad + ":1: tolerance: expected a finite number >= 0, got '-1'");
    refused(one_case, "--repetitions 0", 2, "--repetitions");
  }
  SUBCASE("plugins, solvers and options") {
    refused("solvers: [ipopt, snopt]\n" + one_case, "", 3,
            bad + ":1: solvers[1]: unknown solver 'snopt'; available: ipopt, nlopt");
    refused("solvers: [ipopt, \"nlopt:slsqq\"]\n" + one_case, "", 2,
            bad + ":1: solvers[1]: solver nlopt has no algorithm 'slsqq' (did you mean 'slsqp'?)");
    refused("solvers: [\"ipopt:newton\"]\n" + one_case, "", 2, bad + ":1: solvers[0]: solver ipopt has no algorithm option");
    refused("solvers: [ipopt, ipopt]\n" + one_case, "", 2, bad + ":1: solvers[1]: solver 'ipopt' is listed twice");
    refused(one_case, "--solvers ipopt,snopt", 3, "--solvers: unknown solver 'snopt'");
    refused("cases:\n  - name: a\n    model: sixpoint\n    objective: rms\n", "", 3,
            bad + ":3: cases[0].model: unknown model 'sixpoint'; available:");
    refused("cases:\n  - name: a\n    model: sevenpoint\n    model_options: {nonnegative: maybe}\n    objective: rms\n", "", 2,
            bad + ":4: cases[0].model_options.nonnegative: model sevenpoint: option nonnegative=maybe is invalid");
    refused("cases:\n  - name: a\n    model: sevenpoint\n    objective: rms\n    objective_options:\n      moment: full\n"
            "      momment: full\n",
            "", 2, bad + ":7: cases[0].objective_options.momment: objective rms: unknown option 'momment'");
    refused("solvers: [\"nlopt:mma\"]\nsolver_options:\n  \"nlopt:mma\": {maxevl: 5}\n" + one_case, "", 2,
            bad + ":3: solver_options.nlopt:mma.maxevl: solver nlopt: unknown option 'maxevl' (did you mean 'maxeval'?)");
    refused("solver_options:\n  \"nlopt:mmma\": {maxeval: 5}\n" + one_case, "", 2,
            bad + ":2: solver_options.nlopt:mmma: solver nlopt has no algorithm 'mmma'");
    refused(one_case, "--solver-opt maxeval=5", 2, "--solver-opt: 'maxeval=5' is not of the form SOLVER:key=value");
    refused(one_case, "--solvers ipopt --solver-opt ipopt:tool=1", 2, "--solver-opt ipopt:tool=1: solver ipopt");
  }
  SUBCASE("figures: gnuplot missing is found before any solve") {
    test::write_file(dir / "bad.yaml", one_case);
    const fs::path empty = dir / "empty";
    fs::create_directories(empty);
    const test::CommandResult r = test::run_cli(
        "bench " + quoted(dir / "bad.yaml") + " --output " + quoted(dir / "out.json") + " --plot " + quoted(dir / "fig"),
        "PATH=" + quoted(empty));
    const std::string& output = r.output;
    INFO(output);
    CHECK(r.exit_code == 5);
    CHECK(output.find("gnuplot not found") != std::string::npos);
    CHECK(output.find("cfw bench:") == std::string::npos);  // nothing was solved
    CHECK_FALSE(fs::exists(dir / "out.json"));
    CHECK_FALSE(fs::exists(dir / "fig"));
  }
  SUBCASE("a job that cannot be set up names its case and solver") {
    refused("cases:\n  - name: a\n    model: sevenpoint\n    model_options: {mass_min_factor: 5, mass_max_factor: 5}\n"
            "    objective: rms\n",
            "--solvers nlopt:mma", 2,
            bad + ":2: cases[0] (a), solver nlopt:mma: solver nlopt cannot take equality constraints");
  }
  fs::remove_all(dir);
}

TEST_CASE("bench: a time_limit of .inf or 1e19 is no limit (it overflowed into an instant one)") {
  const fs::path dir = test::fresh_directory("bench_no_limit");
  for (const std::string limit : {".inf", "1e19", "1e10"}) {
    test::write_file(dir / "cases.yaml", "solvers: [ipopt]\ncases:\n  - name: a\n    model: sevenpoint\n    objective: "
                                         "rms\n    time_limit: " + limit + "\n");
    const test::CommandResult r = test::run_cli("bench " + quoted(dir / "cases.yaml") + " --repetitions 1 --quiet "
                                                "--output " + quoted(dir / "out.json"));
    INFO(limit << "\n" << r.output);
    REQUIRE(r.exit_code == 0);
    const nlohmann::json json = test::read_json(dir / "out.json");
    CHECK(json["results"][0]["status"] == "converged");
    CHECK(json["results"][0]["solved"] == true);
  }
  fs::remove_all(dir);
}

TEST_CASE("bench: a case's time_limit stops a solver that ignores it: status time_limit, not solved") {
  const fs::path dir = test::fresh_directory("bench_time_limit");
  test::write_file(dir / "limit.yaml", R"(solvers: [faulty]
cases:
  - name: slow
    model: faulty
    objective: rms
    time_limit: 2
    solver_options:
      faulty: {fault: ignore_limit}
)");
  const test::CommandResult r = test::run_cli("bench " + quoted(dir / "limit.yaml") + " --repetitions 1 --plugin-path " +
                                              quoted(fs::path(CFW_FIXTURE_DIR) / "faults") + " --output " +
                                              quoted(dir / "out.json"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json json = test::read_json(dir / "out.json");
  REQUIRE(json["results"].size() == 1);
  CHECK(json["results"][0]["status"] == "time_limit");
  CHECK(json["results"][0]["backend_status"] == "cfw_time_limit");
  CHECK(json["results"][0]["solved"] == false);
  // 2 s, not less: the limit counts from the start of set-up, which under the sanitizers with
  // another test beside it took most of 0.3 s and left the solver one evaluation.
  CHECK(json["results"][0]["objective"].get<double>() < json["cases"][0]["original_objective"].get<double>());
  fs::remove_all(dir);
}

TEST_CASE("bench: two plugins that share a back-end's state (mumps) never solve at the same time") {
  // Without the shared_state tag the two plugins, having different names, would run side by side
  // on the two threads, and the fixture fails the overlapping solve (exit 3).
  const fs::path dir = test::fresh_directory("bench_shared_state");
  test::write_file(dir / "shared.yaml", R"(solvers: [mumps_a, mumps_b]
cases:
  - {name: a, model: sevenpoint, objective: rms}
  - {name: b, model: sevenpoint, objective: rms}
  - {name: c, model: sevenpoint, objective: rms}
)");
  const test::CommandResult r =
      test::run_cli("bench " + quoted(dir / "shared.yaml") + " --quiet --jobs 2 --repetitions 1 --plugin-path " +
                    quoted(fs::path(CFW_FIXTURE_DIR) / "shared_state") + " --output " + quoted(dir / "out.json"));
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("ran at the same time") == std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("bench and run under mpirun: ranks that read other files, and any command but bench, are refused on every rank") {
  if (test::run_shell("command -v mpirun >/dev/null 2>&1").exit_code != 0) return;  // no MPI launcher here
  std::string mpirun =
      std::string("mpirun -np 2 --oversubscribe") + (::getuid() == 0 ? " --allow-run-as-root" : "") + " ";
  // Open MPI keeps what its start-up allocates until exit, from threads of its own and in libraries
  // without frame pointers, so LeakSanitizer reports it and no suppression can name it: under the
  // sanitizers (scripts/sanitize.sh) the ranks run without leak detection. Every other test checks
  // the same bench code for leaks without mpirun.
  if (const char* asan = std::getenv("ASAN_OPTIONS")) mpirun += "-x ASAN_OPTIONS=" + std::string(asan) + ":detect_leaks=0 ";
  const fs::path dir = test::fresh_directory("bench_mpi_inputs");
  const std::string cases = "solvers: [nlopt:slsqp]\ncases:\n  - {name: a, model: sevenpoint, objective: rms}\n";
  test::write_file(dir / "case_0.yaml", "description: rank 0's\n" + cases);
  test::write_file(dir / "case_1.yaml", "description: rank 1's\n" + cases);
  // Each rank reads the case file of its own rank number: the same command, other files.
  const test::CommandResult mixed = test::run_shell(
      mpirun + "sh -c '\"" + std::string(CFW_CLI) + "\" bench " + (dir / "case_").string() +
      "$OMPI_COMM_WORLD_RANK.yaml --quiet --repetitions 1 --output " + (dir / "out.json").string() + "' 2>&1");
  INFO(mixed.output);
  CHECK(mixed.exit_code == 2);
  CHECK(mixed.output.find("cfw bench under MPI: rank 1 of 2 read another case set (the case file, and the robot, "
                          "trajectory and option files it names) than rank 0") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "out.json"));
  const test::CommandResult run = test::run_shell(mpirun + "'" + std::string(CFW_CLI) +
                                                  "' run --model sevenpoint --objective rms --solver ipopt 2>&1");
  INFO(run.output);
  CHECK(run.exit_code == 2);
  CHECK(run.output.find("cfw run was started by mpirun with 2 processes and would run 2 times") != std::string::npos);
  CHECK(run.output.find("Table") == std::string::npos);  // nothing was solved
  fs::remove_all(dir);
}
