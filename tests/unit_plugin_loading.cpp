#include "support.hpp"

#include <cfw/error.hpp>
#include <cfw/problem.hpp>
#include <cfw/reactions.hpp>
#include <cfw/registry.hpp>

#include <doctest/doctest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <memory>

using namespace cfw;
namespace fs = std::filesystem;

namespace {
std::string fixture(const char* dir) { return std::string(CFW_FIXTURE_DIR) + "/" + dir; }
}  // namespace

// Plugins hold these by reference and call their members, all out of line: what libcfw keeps in
// them can change without changing what a plugin compiled against them relies on (docs/sdk.md, "ABI").
TEST_CASE("plugins: the opaque types plugins see are one pointer to state only libcfw knows") {
  CHECK(sizeof(Problem) == sizeof(void*));
  CHECK(sizeof(ReactionModel) == sizeof(std::shared_ptr<const void>));
  CHECK(sizeof(Options) == sizeof(std::shared_ptr<const void>));
  // A default Options has no state: it reads as one that declares nothing.
  const Options none;
  CHECK(none.owner().empty());
  CHECK(none.native().empty());
  CHECK_THROWS_WITH_AS(none.text("tol"), ": option 'tol' is not declared", OptionError);
}

TEST_CASE("plugins: the shipped plugins are found beside libcfw, with their options") {
  const PluginRegistry registry;
  std::vector<std::string> names;
  for (const auto& entry : registry.list_all()) {
    names.push_back(to_string(entry.info.kind) + "/" + entry.info.name);
    CHECK_FALSE(entry.info.summary.empty());
    CHECK(entry.file.find("cfw_" + to_string(entry.info.kind) + "_" + entry.info.name + ".so") != std::string::npos);
  }
  // Every plugin built from plugins/, in search order (kind, then name).
  CHECK(names == std::vector<std::string>{"model/cloud", "model/counterweight", "model/density", "model/eightpoint", "model/fourpoint",
                                          "model/sevenpoint", "objective/harmonic", "objective/max", "objective/rms", "objective/rms_direct",
                                          "objective/sum", "objective/torque", "solver/ipopt", "solver/nlopt"});
  CHECK(registry.find(PluginKind::solver, "ipopt").info.native_option_prefix == "ipopt");
}

TEST_CASE("plugins: unknown names list what is available") {
  const PluginRegistry registry;
  CHECK_THROWS_WITH_AS(registry.create_solver("snopt", {}),
                       doctest::Contains("unknown solver 'snopt'; available: ipopt, nlopt"), PluginError);
}

TEST_CASE("plugins: files that cannot be used are refused by name, when asked for") {
  CHECK_THROWS_WITH_AS(PluginRegistry({fixture("wrong_api")}).create_model("wrong_api", {}),
                       doctest::Contains("cfw_model_wrong_api.so: plugin API version 5, but this cfw has API version 4"),
                       PluginError);
  CHECK_THROWS_WITH_AS(PluginRegistry({fixture("no_descriptor")}).list(PluginKind::model),
                       doctest::Contains("cfw_model_no_descriptor.so: not a cfw plugin (no cfw_plugin_descriptor symbol)"),
                       PluginError);
  // A run opens only the files it needs: the broken one beside them is never loaded.
  CHECK(PluginRegistry({fixture("wrong_api")}).find(PluginKind::model, "sevenpoint").file.find("wrong_api") ==
        std::string::npos);
  CHECK(PluginRegistry({fixture("wrong_api")}).list(PluginKind::solver).size() == 2);
}

TEST_CASE("plugins: a plugin's kind and name are its file name's") {
  const PluginRegistry registry({fixture("spoof")});
  CHECK_THROWS_WITH_AS(registry.find(PluginKind::solver, "fakeipopt"),
                       doctest::Contains("cfw_solver_fakeipopt.so: declares solver 'ipopt' but its file name says "
                                         "solver 'fakeipopt'"),
                       PluginError);
  // It does not replace the real ipopt, which is found and loaded with its version and SHA-256.
  const PluginEntry ipopt = registry.find(PluginKind::solver, "ipopt");
  CHECK(ipopt.file == PluginRegistry::default_directory() + "/cfw_solver_ipopt.so");
  CHECK(ipopt.info.version == "1.0.0");
  const test::CommandResult sha = cfw::test::run_shell("sha256sum '" + ipopt.file + "'");
  CHECK(sha.output.substr(0, 64) == ipopt.sha256);
  // Names that cannot be a file name are unknown, not a path.
  CHECK_THROWS_WITH_AS(registry.find(PluginKind::solver, "../spoof/cfw_solver_fakeipopt"),
                       doctest::Contains("unknown solver '../spoof/cfw_solver_fakeipopt'; available: fakeipopt, ipopt"),
                       PluginError);
}

TEST_CASE("plugins: a plugin that exits, crashes, aborts or throws while loading is named, and cfw goes on") {
  const PluginRegistry registry({fixture("loading")});
  CHECK_THROWS_WITH_AS(registry.find(PluginKind::model, "exit"),
                       doctest::Contains("cfw_model_exit.so: ended the process while loading (exit status 0)"), PluginError);
  CHECK_THROWS_WITH_AS(registry.find(PluginKind::model, "segv"),
                       doctest::Contains("cfw_model_segv.so: crashed while loading (signal 11"), PluginError);
  CHECK_THROWS_WITH_AS(registry.find(PluginKind::model, "abort"),
                       doctest::Contains("cfw_model_abort.so: crashed while loading (signal 6"), PluginError);
  CHECK_THROWS_WITH_AS(registry.find(PluginKind::model, "info_throws"),
                       doctest::Contains("cfw_model_info_throws.so: info() threw an exception not derived from "
                                         "std::exception"),
                       PluginError);
  // The survey lists every plugin that loads and names each file that does not.
  const PluginSurvey survey = registry.survey();
  CHECK(survey.plugins.size() == 14);
  std::vector<std::string> failed;
  for (const PluginFailure& failure : survey.failures) failed.push_back(fs::path(failure.file).filename().string());
  CHECK(failed == std::vector<std::string>{"cfw_model_abort.so", "cfw_model_exit.so", "cfw_model_info_throws.so",
                                           "cfw_model_segv.so"});
  CHECK_NOTHROW(registry.create_model("sevenpoint", {}));
}

TEST_CASE("plugins: junk and dangling symlinks in a search directory affect only a run that asks for them") {
  const fs::path dir = cfw::test::fresh_directory("plugins_junk");
  cfw::test::write_file(dir / "cfw_solver_junk.so", "not an ELF file\n");
  fs::create_symlink(dir / "nothere.so", dir / "cfw_solver_dangling.so");
  const PluginRegistry registry({dir.string()});
  CHECK_NOTHROW(registry.create_solver("ipopt", {}));
  CHECK_THROWS_WITH_AS(registry.create_solver("junk", {}), doctest::Contains("cfw_solver_junk.so: cannot load plugin"),
                       PluginError);
  CHECK_THROWS_WITH_AS(registry.create_solver("dangling", {}),
                       doctest::Contains("cfw_solver_dangling.so: cannot read the plugin file"), PluginError);
  CHECK(registry.survey().failures.size() == 2);
  fs::remove_all(dir);
}

TEST_CASE("plugins: files and directories others can write to are refused, unless allowed") {
  const fs::path dir = cfw::test::fresh_directory("plugins_trust");
  fs::permissions(dir, fs::perms(0755));  // whatever the umask; the test makes its own bad permissions
  fs::copy_file(fixture("override") + "/cfw_model_sevenpoint.so", dir / "cfw_model_sevenpoint.so");
  fs::permissions(dir / "cfw_model_sevenpoint.so", fs::perms(0755));
  const auto refusal = [&] {
    try {
      PluginRegistry({dir.string()}).find(PluginKind::model, "sevenpoint");
    } catch (const PluginError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  REQUIRE(refusal().empty());
  fs::permissions(dir / "cfw_model_sevenpoint.so", fs::perms::group_write, fs::perm_options::add);
  CHECK(refusal().find((dir / "cfw_model_sevenpoint.so").string() + ": the plugin file is writable by group (mode 0") == 0);
  fs::permissions(dir / "cfw_model_sevenpoint.so", fs::perms::group_write, fs::perm_options::remove);
  fs::permissions(dir, fs::perms::others_write, fs::perm_options::add);
  CHECK(refusal().find(dir.string() + ": the plugin directory is writable by others (mode 0") == 0);
  CHECK(refusal().find("--allow-untrusted-plugins") != std::string::npos);
  fs::permissions(dir, fs::perms::others_write, fs::perm_options::remove);
  // Owned by another user who is not root (as ssh treats key files): only root can give a file away.
  if (::geteuid() == 0) {
    REQUIRE(::chown((dir / "cfw_model_sevenpoint.so").c_str(), 65534, 65534) == 0);  // nobody
    CHECK(refusal().find((dir / "cfw_model_sevenpoint.so").string() +
                         ": the plugin file is owned by user 65534, neither root nor the current user") == 0);
  } else {
    MESSAGE("not root: the other-owner case is not run");
  }
  // Allowed explicitly, it loads; the refusal is the registry's, not the file's.
  CHECK(PluginRegistry({dir.string()}, {true}).find(PluginKind::model, "sevenpoint").file ==
        (dir / "cfw_model_sevenpoint.so").string());
  fs::remove_all(dir);
}

TEST_CASE("plugins: a --plugin-path that is not a directory is bad input") {
  CHECK_THROWS_WITH_AS(PluginRegistry({"/nonexistent/plugins"}), "--plugin-path /nonexistent/plugins: no such directory",
                       InputError);
  CHECK_THROWS_WITH_AS(PluginRegistry({cfw::test::source_path("README.md")}),
                       doctest::Contains("README.md: not a directory"), InputError);
}

TEST_CASE("plugins: text from a plugin or a file is printed with its control characters escaped") {
  CHECK(printable("ipopt\n\x1b[31merror: fake\t\r\x7f") == "ipopt\\n\\x1b[31merror: fake\\t\\r\\x7f");
  CHECK(printable("m\xc2\xb5 \xe2\x80\x94 ok") == "m\xc2\xb5 \xe2\x80\x94 ok");       // UTF-8 stays
  CHECK(printable("\xc2\x9b" "31m \xff\xc3") == "\\xc2\\x9b31m \\xff\\xc3");                // C1 CSI, invalid bytes
  CHECK(printable(std::string("a\0b", 3)) == "a\\x00b");
}

TEST_CASE("plugins: options are checked against each plugin's table and its back-end") {
  const PluginRegistry registry;
  CHECK_THROWS_WITH_AS(registry.create_model("sevenpoint", {{"nonnegativ", "true"}}),
                       "model sevenpoint: unknown option 'nonnegativ' (did you mean 'nonnegative'?); valid options: "
                       "nonnegative, mass_min_factor, mass_max_factor",
                       OptionError);
  CHECK_THROWS_WITH_AS(registry.create_solver("ipopt", {{"ipopt.tool", "1e-8"}}), doctest::Contains("tool"), OptionError);
  CHECK_NOTHROW(registry.create_solver("ipopt", {{"ipopt.tol", "1e-9"}}));
  CHECK_THROWS_WITH_AS(registry.create_solver("nlopt", {{"algorithm", "bfgs"}}),
                       doctest::Contains("expected one of slsqp, mma, ccsaq, cobyla, auglag"), OptionError);
}
