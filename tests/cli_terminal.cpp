// The command line at the terminal and for scripts: byte-identical JSON across runs and thread
// counts (timings aside), progress only on a terminal, --verbose, help, describe, atomic outputs.
#include "support.hpp"

#include <cfw/registry.hpp>

#include <doctest/doctest.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <functional>
#include <sstream>

using namespace cfw;
namespace fs = std::filesystem;
using ordered = nlohmann::ordered_json;

namespace {

const std::string kRun = "run --model sevenpoint --objective rms --solver ipopt";

std::string shell_quoted(const fs::path& path) { return fmt::format("'{}'", path.string()); }

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// The file's bytes with the documented timing fields removed (docs/commands.md, "Determinism"). Parsed
// keeping the key order, so that dumping the unchanged document gives the file's bytes back
// (checked): what is compared is the output as written, less those fields only.
std::string without_timings(const fs::path& path, const std::function<void(ordered&)>& remove) {
  const std::string text = read_file(path);
  ordered document = ordered::parse(text);
  REQUIRE(document.dump(2) + "\n" == text);
  remove(document);
  return document.dump(2) + "\n";
}

void remove_run_timings(ordered& document) {
  REQUIRE(document.contains("timings"));
  CHECK(document["timings"].size() == 2);  // setup_seconds, solve_seconds
  document.erase("timings");
}

void remove_bench_timings(ordered& document) {
  for (auto& result : document["results"]) {
    result.erase("seconds");
    result.erase("setup_seconds");
    result["ratio"].erase("time");
  }
  for (auto& solver : document["profile"]["solvers"]) solver.erase("time");
  document.erase("run");
}

// A CSV file without the given (1-based, inclusive) range of columns.
std::string without_columns(const fs::path& path, std::size_t first, std::size_t last) {
  std::istringstream lines(read_file(path));
  std::string out;
  for (std::string line; std::getline(lines, line);) {
    std::istringstream cells(line);
    std::size_t column = 0;
    for (std::string cell; std::getline(cells, cell, ',');)
      if (++column < first || column > last) out += cell + ",";
    out += "\n";
  }
  return out;
}

// `arguments` run under a pseudo-terminal (util-linux script), so that stderr is a terminal.
test::CommandResult run_at_terminal(const std::string& arguments) {
  return test::run_shell("script -qec \"'" + std::string(CFW_CLI) + "' " + arguments + "\" /dev/null < /dev/null");
}

// The progress line's erase sequence or text ('\r' alone is no sign: a terminal ends lines "\r\n").
bool has_progress_bytes(const std::string& output) {
  for (const char* mark : {"\033[K", "cfw run: ", "cfw bench: 0/"})
    if (output.find(mark) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE("determinism: cfw run and cfw analyze write the same bytes every time, timings aside") {
  const fs::path dir = test::fresh_directory("determinism_run");
  // Ipopt's MUMPS is built with OpenMP: its thread count must not change the result either.
  const std::vector<std::pair<std::string, std::string>> runs{{"OMP_NUM_THREADS=1", "ipopt1.json"},
                                                              {"OMP_NUM_THREADS=2", "ipopt2.json"},
                                                              {"OMP_NUM_THREADS=2", "ipopt3.json"}};
  for (const auto& [environment, name] : runs) {
    const test::CommandResult r = test::run_cli(kRun + " --output " + shell_quoted(dir / name), environment);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
  }
  const std::string first = without_timings(dir / "ipopt1.json", remove_run_timings);
  CHECK(without_timings(dir / "ipopt2.json", remove_run_timings) == first);
  CHECK(without_timings(dir / "ipopt3.json", remove_run_timings) == first);
  // The timings are all that was removed: the solver object keeps no wall time of its own.
  CHECK_FALSE(ordered::parse(first)["solver"].contains("seconds"));

  for (const char* name : {"nlopt1.json", "nlopt2.json"}) {
    const test::CommandResult r =
        test::run_cli("run --model sevenpoint --objective rms --solver nlopt --output " + shell_quoted(dir / name));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
  }
  CHECK(without_timings(dir / "nlopt1.json", remove_run_timings) ==
        without_timings(dir / "nlopt2.json", remove_run_timings));

  // analyze has no timings at all: the whole files are equal.
  for (const char* name : {"analysis1.json", "analysis2.json"})
    REQUIRE(test::run_cli("analyze --output " + shell_quoted(dir / name)).exit_code == 0);
  CHECK(read_file(dir / "analysis1.json") == read_file(dir / "analysis2.json"));
  fs::remove_all(dir);
}

TEST_CASE("determinism: cfw bench writes the same JSON and CSV bytes with 1 or 2 jobs, timings aside") {
  const fs::path dir = test::fresh_directory("determinism_bench");
  const std::string cases = shell_quoted(test::source_path("bench/cases/small.yaml"));
  for (const auto& [jobs, name] : std::vector<std::pair<int, std::string>>{{1, "a"}, {2, "b"}, {2, "c"}}) {
    const test::CommandResult r =
        test::run_cli(fmt::format("bench {} --repetitions 1 --jobs {} --output {} --csv {}", cases, jobs,
                                  shell_quoted(dir / (name + ".json")), shell_quoted(dir / (name + ".csv"))));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
  }
  const std::string json = without_timings(dir / "a.json", remove_bench_timings);
  CHECK(without_timings(dir / "b.json", remove_bench_timings) == json);
  CHECK(without_timings(dir / "c.json", remove_bench_timings) == json);
  // Columns 14-20 are the timings (docs/bench.md, Outputs).
  const std::string csv = without_columns(dir / "a.csv", 14, 20);
  CHECK(csv.find("seconds") == std::string::npos);
  CHECK(csv.find("ratio_evaluations") != std::string::npos);
  CHECK(without_columns(dir / "b.csv", 14, 20) == csv);
  CHECK(without_columns(dir / "c.csv", 14, 20) == csv);
  fs::remove_all(dir);
}

TEST_CASE("terminal: a progress line only when stderr is a terminal and --quiet is not given") {
  const test::CommandResult piped = test::run_cli(kRun);
  INFO(piped.output);
  REQUIRE(piped.exit_code == 0);
  CHECK_FALSE(has_progress_bytes(piped.output));
  CHECK(piped.output.find("evaluations, objective") == std::string::npos);

  const test::CommandResult terminal = run_at_terminal(kRun);
  INFO(terminal.output);
  REQUIRE(terminal.exit_code == 0);
  CHECK(terminal.output.find("\r\033[Kcfw run: 1 evaluations, objective ") != std::string::npos);
  CHECK(terminal.output.find("\r\033[K") < terminal.output.find("Table 2"));  // erased before the report

  const test::CommandResult quiet = run_at_terminal(kRun + " --quiet");
  INFO(quiet.output);
  REQUIRE(quiet.exit_code == 0);
  CHECK(quiet.output.find("Table 2") != std::string::npos);
  CHECK_FALSE(has_progress_bytes(quiet.output));

  const test::CommandResult bench =
      run_at_terminal("bench " + shell_quoted(test::source_path("bench/cases/small.yaml")) + " --repetitions 1 --quiet");
  INFO(bench.output);
  REQUIRE(bench.exit_code == 0);
  CHECK_FALSE(has_progress_bytes(bench.output));
}

TEST_CASE("terminal: --verbose shows Ipopt's log, or for nlopt one line per objective evaluation") {
  const fs::path dir = test::fresh_directory("verbose");
  const test::CommandResult ipopt = test::run_cli(kRun + " --verbose --output " + shell_quoted(dir / "verbose.json"));
  INFO(ipopt.output);
  REQUIRE(ipopt.exit_code == 0);
  CHECK(ipopt.output.find("This is Ipopt version") != std::string::npos);
  CHECK(ipopt.output.find("EXIT: Optimal Solution Found.") != std::string::npos);
  REQUIRE(test::run_cli(kRun + " --output " + shell_quoted(dir / "plain.json")).exit_code == 0);
  // --verbose changes no output file (the print_level it sets is not the user's option).
  CHECK(without_timings(dir / "verbose.json", remove_run_timings) ==
        without_timings(dir / "plain.json", remove_run_timings));

  const test::CommandResult nlopt = test::run_cli(
      "run --model sevenpoint --objective rms --solver nlopt --verbose --output " + shell_quoted(dir / "nlopt.json"));
  INFO(nlopt.output);
  REQUIRE(nlopt.exit_code == 0);
  const auto json = test::read_json(dir / "nlopt.json");
  const long evaluations = json["solver"]["evaluations"].get<long>();
  REQUIRE(evaluations > 1);
  long traced = 0;
  std::istringstream lines(nlopt.output);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("evaluation ", 0) == 0) {
      ++traced;
      CHECK(line.rfind(fmt::format("evaluation {}: objective ", traced), 0) == 0);
    }
  CHECK(traced == evaluations);  // every evaluation of the solve, in order

  const test::CommandResult both = test::run_cli(kRun + " --verbose --quiet");
  CHECK(both.exit_code == 2);
  CHECK(both.output.find("--quiet excludes --verbose") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("terminal: cfw help COMMAND prints what cfw COMMAND --help prints") {
  for (const char* command : {"run", "analyze", "plot", "bench", "plugins", "describe", "help"}) {
    const test::CommandResult help = test::run_cli(std::string("help ") + command);
    const test::CommandResult flag = test::run_cli(std::string(command) + " --help");
    INFO(command << "\n" << help.output);
    CHECK(help.exit_code == 0);
    CHECK(flag.exit_code == 0);
    CHECK(help.output.find("Usage:") != std::string::npos);
    CHECK(help.output == flag.output);
  }
  const test::CommandResult top = test::run_cli("help");
  CHECK(top.exit_code == 0);
  CHECK(top.output == test::run_cli("--help").output);
  CHECK(top.output.find("describe") != std::string::npos);

  const test::CommandResult unknown = test::run_cli("help runn");
  CHECK(unknown.exit_code == 2);
  CHECK(unknown.output ==
        "error: unknown command 'runn'; commands: run, analyze, plot, bench, plugins, describe, help\n");
}

TEST_CASE("terminal: cfw describe NAME gives the plugin's kind, version, summary and every option") {
  const PluginRegistry registry;
  for (const auto& [kind, name] : std::vector<std::pair<PluginKind, std::string>>{
           {PluginKind::solver, "ipopt"}, {PluginKind::solver, "nlopt"}, {PluginKind::model, "sevenpoint"}}) {
    const test::CommandResult r = test::run_cli("describe " + name);
    INFO(r.output);
    CHECK(r.exit_code == 0);
    const PluginInfo info = registry.find(kind, name).info;
    CHECK(r.output.rfind(fmt::format("{} {} {}\n  {}\n", to_string(info.kind), info.name, info.version, info.summary), 0) ==
          0);
    REQUIRE_FALSE(info.options.empty());
    for (const OptionSpec& option : info.options) {
      const std::string line = fmt::format("  option {} ({}, default {}): {}", option.name, to_string(option.type),
                                           option.default_value.empty() ? "\"\"" : option.default_value, option.help);
      CHECK_MESSAGE(r.output.find(line) != std::string::npos, line);
      for (const auto& choice : option.choices) CHECK(r.output.find(choice) != std::string::npos);
    }
  }
  CHECK(test::run_cli("describe ipopt").output.find("option ipopt.<name>: passed through") != std::string::npos);

  const test::CommandResult unknown = test::run_cli("describe ipopz");
  CHECK(unknown.exit_code == 2);
  CHECK(unknown.output.rfind("error: unknown plugin 'ipopz'; known plugins: ", 0) == 0);
  for (const PluginEntry& entry : registry.list_all()) {
    const bool listed = unknown.output.find(fmt::format(" {},", entry.info.name)) != std::string::npos ||
                        unknown.output.find(fmt::format(" {} (searched", entry.info.name)) != std::string::npos;
    CHECK_MESSAGE(listed, entry.info.name);
  }
}

TEST_CASE("outputs: when the second output cannot be created, the first does not appear either") {
  const fs::path dir = test::fresh_directory("atomic");
  const fs::path json = dir / "result.json";
  const test::CommandResult r =
      test::run_cli(kRun + " --output " + shell_quoted(json) + " --urdf-out " + shell_quoted(dir / "missing" / "robot.urdf"));
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("error: " + (dir / "missing" / "robot.urdf").string() +
                      ": cannot create output file: No such file or directory") != std::string::npos);
  CHECK_FALSE(fs::exists(json));
  CHECK(fs::is_empty(dir));  // no temporary left behind either
  fs::remove_all(dir);
}
