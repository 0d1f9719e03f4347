// Output files (cfw::OutputTransaction and every command that writes): exclusive temporaries that
// no pre-created symlink can redirect, outputs that are inputs or each other refused before any
// work, all-or-nothing multi-file output with roll-back, and SIGINT/SIGTERM leaving no trace.
#include "support.hpp"

#include <cfw/error.hpp>
#include <cfw/io.hpp>

#include <doctest/doctest.h>

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <set>
#include <spawn.h>
#include <thread>

extern char** environ;

using namespace cfw;
namespace fs = std::filesystem;

namespace {

const std::string kRun = "run --model sevenpoint --objective rms --solver ipopt";

std::string quoted(const fs::path& path) { return "'" + path.string() + "'"; }

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.insert(entry.path().filename().string());
  return names;
}

// Runs cfw, expects `exit_code` and `message` in its output.
test::CommandResult refused(const std::string& arguments, int exit_code, const std::string& message) {
  const test::CommandResult r = test::run_cli(arguments);
  INFO("cfw " << arguments << "\n" << r.output);
  CHECK(r.exit_code == exit_code);
  CHECK(r.output.find(message) != std::string::npos);
  return r;
}

// cfw started without a shell, so that the test knows its pid and can signal it.
pid_t spawn_cfw(const std::vector<std::string>& arguments, const std::string& path_variable = "") {
  std::vector<std::string> words{CFW_CLI};
  words.insert(words.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (auto& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);
  std::vector<std::string> environment;
  for (char** e = environ; *e != nullptr; ++e)
    if (path_variable.empty() || std::string(*e).rfind("PATH=", 0) != 0) environment.emplace_back(*e);
  if (!path_variable.empty()) environment.push_back("PATH=" + path_variable);
  std::vector<char*> envp;
  for (auto& variable : environment) envp.push_back(variable.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  // Default dispositions: a test runner started in the background may ignore SIGINT.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  posix_spawnattr_setsigdefault(&attributes, &signals);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGDEF);
  pid_t pid = 0;
  REQUIRE(posix_spawn(&pid, words[0].c_str(), &actions, &attributes, argv.data(), envp.data()) == 0);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  return pid;
}

// Waits (up to 60 s: a loaded machine) until `ready` holds; false if cfw ended first.
template <class Ready>
bool wait_until(pid_t pid, Ready ready) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    if (ready()) return true;
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

int exit_status(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

bool has_temporary(const fs::path& dir) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) return false;
  for (const auto& entry : fs::directory_iterator(dir, error))
    if (entry.path().filename().string().find(".tmp.") != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE("outputs: a symlink pre-created at the old predictable temporary name or at the output is not followed") {
  const fs::path dir = test::fresh_directory("outputs_symlink");
  test::write_file(dir / "victim.txt", "precious");
  test::write_file(dir / "victim2.txt", "precious too");
  fs::create_symlink(dir / "victim2.txt", dir / "linked.json");
  // exec keeps the shell's pid: the symlink has exactly the name the old cfw's temporary had.
  const test::CommandResult r = test::run_shell("cd " + quoted(dir) + " && ln -s victim.txt out.json.tmp.$$ && exec '" +
                                                CFW_CLI + "' analyze --output out.json --urdf-out linked.json 2>&1");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(read_file(dir / "victim.txt") == "precious");
  CHECK(read_file(dir / "victim2.txt") == "precious too");
  CHECK_FALSE(fs::is_symlink(dir / "out.json"));
  CHECK(test::read_json(dir / "out.json").contains("rms"));
  CHECK_FALSE(fs::is_symlink(dir / "linked.json"));  // replaced by the URDF, not written through
  CHECK(read_file(dir / "linked.json").find("<robot") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("outputs: an output that is an input, or another output, is refused before any work, naming both") {
  const fs::path dir = test::fresh_directory("outputs_clash");
  const fs::path robot = dir / "robot.yaml", cases = dir / "cases.yaml", points = dir / "points.yaml";
  fs::copy_file(test::source_path("data/robots/puma560.yaml"), robot);
  const std::string robot_text = read_file(robot);
  SUBCASE("the robot file, by any name") {
    for (const std::string& flag : {"--output", "--urdf-out"})
      refused("analyze --robot " + quoted(robot) + " " + flag + " " + quoted(robot), 2,
              flag + " '" + robot.string() + "' is the same file as the robot file '" + robot.string() + "'");
    refused("analyze --robot " + quoted(robot) + " --output " + quoted(dir / "." / ".." / dir.filename() / "robot.yaml"),
            2, "is the same file as the robot file");
    fs::create_symlink(robot, dir / "link.yaml");
    refused(kRun + " --robot " + quoted(robot) + " --output " + quoted(dir / "link.yaml"), 2,
            "is the same file as the robot file");
    refused(kRun + " --robot " + quoted(dir / "link.yaml") + " --csv " + quoted(dir) + " --output " + quoted(robot), 2,
            "is the same file as the robot file");
  }
  SUBCASE("a file the solver writes (ipopt.output_file) or a model reads (points): declared by the plugin") {
    refused(kRun + " --robot " + quoted(robot) + " --solver-opt ipopt.output_file=" + quoted(robot), 2,
            "solver ipopt: option ipopt.output_file '" + robot.string() + "' is the same file as the robot file");
    refused(kRun + " --solver-opt ipopt.output_file=" + quoted(dir / "ipopt.log") + " --output " +
                quoted(dir / "ipopt.log"),
            2, "solver ipopt: option ipopt.output_file '" + (dir / "ipopt.log").string() + "' is the same file as --output '");
    test::write_file(points, "- {link: 1, points: [[0, 0, 0]]}\n");
    refused("run --model cloud --model-opt points=" + quoted(points) + " --objective rms --solver ipopt --output " +
                quoted(points),
            2, "--output '" + points.string() + "' is the same file as the model cloud: option points '");
  }
  SUBCASE("bench: the case file, and two outputs in one file") {
    test::write_file(cases, "cases:\n  - {name: a, model: sevenpoint, objective: rms}\n");
    const std::string case_text = read_file(cases);
    refused("bench " + quoted(cases) + " --quiet --output " + quoted(cases), 2,
            "--output '" + cases.string() + "' is the same file as the case file");
    CHECK(read_file(cases) == case_text);
    refused("bench " + quoted(cases) + " --quiet --output " + quoted(dir / "b.json") + " --csv " + quoted(dir / "b.json"),
            2, "--csv '" + (dir / "b.json").string() + "' is the same file as --output '");
    CHECK_FALSE(fs::exists(dir / "b.json"));
  }
  CHECK(read_file(robot) == robot_text);
  fs::remove_all(dir);
}

TEST_CASE("outputs: every output place is checked before the solve, and a failed command leaves nothing") {
  const fs::path dir = test::fresh_directory("outputs_places");
  SUBCASE("a missing directory: exit 2 before solving (a solve that fails would have given exit 4)") {
    const test::CommandResult r =
        refused(kRun + " --solver-opt max_iter=1 --output /nonexistent/x.json", 2,
                "/nonexistent/x.json: cannot create output file: No such file or directory");
    CHECK(r.output.find("did not converge") == std::string::npos);
    refused("bench --quiet --solvers ipopt --output /nonexistent/x.json", 2, "/nonexistent/x.json: cannot create");
  }
  SUBCASE("a directory as the URDF file: Is a directory, and the JSON does not appear") {
    fs::create_directories(dir / "r");
    refused(kRun + " --output " + quoted(dir / "r.json") + " --urdf-out " + quoted(dir / "r"), 2,
            (dir / "r").string() + ": cannot create output file: Is a directory");
    CHECK(entries(dir) == std::set<std::string>{"r"});
  }
  SUBCASE("a CSV directory to create is not left behind when another output fails") {
    refused("analyze --csv " + quoted(dir / "newcsv") + " --output " + quoted(dir / "nodir" / "x.json"), 2,
            "x.json: cannot create output file: No such file or directory");
    CHECK(fs::is_empty(dir));
  }
  SUBCASE("--csv onto a regular file, or where no directory can be made: exit 2, not 1") {
    test::write_file(dir / "file", "x");
    refused("analyze --csv " + quoted(dir / "file"), 2, "reactions.csv: cannot create output file: Not a directory");
    refused("analyze --csv /proc/cfw-csv", 2, "/proc/cfw-csv: cannot create the --csv directory: ");
    CHECK(entries(dir) == std::set<std::string>{"file"});
  }
  SUBCASE("an empty path is refused, not ignored") {
    for (const std::string command : {"analyze --output ''", "analyze --csv ''", "analyze --urdf-out ''",
                                      "analyze --plot ''", "bench --output ''", "plot --csv x --output ''"}) {
      const test::CommandResult r = test::run_cli(command);
      INFO(command << "\n" << r.output);
      CHECK(r.exit_code == 2);
      CHECK(r.output.find("empty path") != std::string::npos);
    }
  }
  fs::remove_all(dir);
}

TEST_CASE("outputs: a JSON output of a name that is not UTF-8 is refused naming the field, after the report") {
  const fs::path dir = test::fresh_directory("outputs_utf8");
  std::string robot = read_file(test::source_path("data/robots/puma560.yaml"));
  const auto name = robot.find("name:");
  REQUIRE(name != std::string::npos);
  robot.insert(robot.find('\n', name), "caf\xE9");  // Latin-1, not UTF-8
  test::write_file(dir / "robot.yaml", robot);
  const test::CommandResult r = refused("analyze --robot " + quoted(dir / "robot.yaml") + " --output " +
                                            quoted(dir / "a.json") + " --csv " + quoted(dir / "csv"),
                                        2, "cannot write the JSON output: robot.name is not valid UTF-8 text (");
  CHECK(r.output.find("\\xE9") != std::string::npos);
  CHECK(r.output.find("RMS over the trajectory") != std::string::npos);  // the work is reported
  CHECK(r.output.find("internal error") == std::string::npos);
  CHECK(entries(dir) == std::set<std::string>{"robot.yaml"});
  const fs::path latin1 = dir / "r\xFF.yaml";  // a file name that is not UTF-8
  fs::copy_file(test::source_path("data/robots/puma560.yaml"), latin1);
  refused("analyze --robot " + quoted(latin1) + " --output " + quoted(dir / "a.json"), 2,
          "robot.source is not valid UTF-8 text");
  fs::remove_all(dir);
}

TEST_CASE("outputs: OutputTransaction replaces every file or none, and reports the errno of the failure") {
  const fs::path dir = test::fresh_directory("outputs_transaction");
  const std::string a = (dir / "a.txt").string(), b = (dir / "b.txt").string();
  test::write_file(a, "old a");
  {
    OutputTransaction outputs;
    outputs.add_output(a, "--a");
    outputs.add_output(b, "--b");
    outputs.prepare();
    outputs.write(a, "new a");
    outputs.write(b, "new b");
    // After the check, b's place becomes a non-empty directory: its rename fails, a is put back.
    fs::create_directories(dir / "b.txt" / "inside");
    CHECK_THROWS_WITH_AS(outputs.commit(), doctest::Contains("b.txt: cannot move the output file into place: Is a directory"),
                         InputError);
  }
  CHECK(read_file(a) == "old a");
  CHECK(entries(dir) == std::set<std::string>{"a.txt", "b.txt"});  // no temporary, no backup
  fs::remove_all(dir / "b.txt");
  {
    OutputTransaction outputs;
    outputs.add_output(a, "--a");
    outputs.add_output(b, "--b");
    outputs.prepare();
    outputs.write(a, "new a");
    outputs.write(b, "new b");
    outputs.commit();
  }
  CHECK(read_file(a) == "new a");
  CHECK(read_file(b) == "new b");
  CHECK(entries(dir) == std::set<std::string>{"a.txt", "b.txt"});
  fs::remove_all(dir);
}

TEST_CASE("outputs: SIGTERM and SIGINT remove every temporary and end gnuplot; exit 143 and 130") {
  const fs::path dir = test::fresh_directory("outputs_signal");
  SUBCASE("while run computes, its --csv temporaries already made") {
    // A solver that sleeps in solve(): the temporaries exist from before the solve, however slow the
    // set-up (a sanitizer build), and the run is still computing when the signal comes.
    for (const int signal : {SIGTERM, SIGINT}) {
      const fs::path csv = dir / "csv";
      const pid_t pid = spawn_cfw({"run", "--plugin-path", std::string(CFW_FIXTURE_DIR) + "/faults", "--model",
                                   "sevenpoint", "--objective", "rms", "--solver", "faulty", "--solver-opt",
                                   "fault=sleep", "--solver-opt", "call=solve", "--csv", csv.string(), "--output",
                                   (dir / "a.json").string()});
      REQUIRE(wait_until(pid, [&] { return has_temporary(csv) && has_temporary(dir); }));
      ::kill(pid, signal);
      CHECK(exit_status(pid) == 128 + signal);
      CHECK(entries(dir).empty());  // the CSV directory it made is gone too
    }
  }
  SUBCASE("while gnuplot draws: the .cfw-plot directory removed, gnuplot ended") {
    fs::create_directories(dir / "bin");
    // A gnuplot that says it started, then never finishes.
    test::write_file(dir / "bin" / "gnuplot",
                     "#!/bin/sh\necho $$ > " + quoted(dir / "gnuplot.pid") + ".tmp\nmv " + quoted(dir / "gnuplot.pid") +
                         ".tmp " + quoted(dir / "gnuplot.pid") + "\nexec sleep 60\n");
    fs::permissions(dir / "bin" / "gnuplot", fs::perms::owner_all);
    const pid_t pid = spawn_cfw({"analyze", "--plot", (dir / "fig").string()}, (dir / "bin").string() + ":/usr/bin:/bin");
    REQUIRE(wait_until(pid, [&] { return fs::exists(dir / "gnuplot.pid"); }));
    const pid_t gnuplot = std::stoi(read_file(dir / "gnuplot.pid"));
    ::kill(pid, SIGTERM);
    CHECK(exit_status(pid) == 143);
    CHECK(::kill(gnuplot, 0) != 0);  // ended (and reaped by cfw)
    CHECK(entries(dir) == std::set<std::string>{"bin", "gnuplot.pid"});
  }
  fs::remove_all(dir);
}
