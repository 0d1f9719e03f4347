// No binary of cfw loads libraries from the current directory: no RPATH/RUNPATH entry of the
// build tree is empty or relative (scripts/check_runpath.sh, which CI also runs on an install).
#include "support.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <map>
#include <set>
#include <sstream>

namespace fs = std::filesystem;

namespace {
// The libraries `elf` names as NEEDED (readelf -d).
std::set<std::string> needed_libraries(const std::string& elf) {
  const cfw::test::CommandResult r =
      cfw::test::run_shell("readelf -d '" + elf + "' | sed -n 's/.*(NEEDED).*\\[\\(.*\\)\\]$/\\1/p'");
  REQUIRE(r.exit_code == 0);
  std::set<std::string> names;
  std::istringstream lines(r.output);
  for (std::string name; std::getline(lines, name);) names.insert(name);
  return names;
}

std::string in_quotes(const fs::path& path) { return "'" + path.string() + "'"; }

// The dynamic symbols `elf` defines, or (undefined) those it needs and must find (nm -D: 'U', not
// the weak 'w'), without their version (name@VERSION, name@@VERSION).
std::set<std::string> dynamic_symbols(const fs::path& elf, bool undefined) {
  const cfw::test::CommandResult r = cfw::test::run_shell(
      "nm -D " + std::string(undefined ? "--undefined-only " : "--defined-only ") + in_quotes(elf) +
      (undefined ? " | awk '$1 == \"U\" { print $2 }'" : " | awk 'NF == 3 { print $3 }'") + " | sed 's/@.*//'");
  REQUIRE(r.exit_code == 0);
  std::set<std::string> names;
  std::istringstream lines(r.output);
  for (std::string name; std::getline(lines, name);) names.insert(name);
  return names;
}

// Where the loader finds each library `elf` needs, by name (ldd).
std::map<std::string, fs::path> resolved_libraries(const fs::path& elf) {
  const cfw::test::CommandResult r =
      cfw::test::run_shell("ldd " + in_quotes(elf) + " | awk '$2 == \"=>\" && $3 ~ /^\\// { print $1, $3 }'");
  REQUIRE(r.exit_code == 0);
  std::map<std::string, fs::path> paths;
  std::istringstream lines(r.output);
  for (std::string name, path; lines >> name >> path;) paths[name] = path;
  return paths;
}
}  // namespace

TEST_CASE("runpath: a library in the current directory named like one cfw needs does not run inside cfw") {
  const fs::path dir = cfw::test::fresh_directory("runpath_hijack");
  const fs::path cfw_binary = CFW_CLI;
  const fs::path libcfw = cfw_binary.parent_path().parent_path() / "lib" / "libcfw.so";
  std::set<std::string> names = needed_libraries(cfw_binary.string());
  names.merge(needed_libraries(libcfw.string()));
  REQUIRE(names.count("libconsole_bridge.so.1.0") == 1);  // through urdfdom: the library of the report
  // Each copy's constructor ends the process with status 66.
  for (const std::string& name : names) fs::copy_file(CFW_HIJACK_LIBRARY, dir / name);
  const cfw::test::CommandResult r = cfw::test::run_shell("cd " + in_quotes(dir) + " && " + in_quotes(cfw_binary) + " --version 2>&1");
  CHECK(r.exit_code == 0);
  CHECK(r.output == "cfw 0.1.0\n");
  fs::remove_all(dir);
}

// A plugin that uses a library only libcfw links (fmt, once) loads because libcfw brought it in:
// its real ABI then includes libcfw's private dependencies. cfw_add_plugin links with -z defs.
TEST_CASE("plugins: every symbol a plugin needs is defined by a library it names as NEEDED") {
  std::map<fs::path, std::set<std::string>> defined;  // per library, read once
  int plugins = 0;
  for (const auto& file : fs::directory_iterator(fs::path(CFW_BUILD_DIR) / "lib" / "cfw" / "plugins")) {
    if (file.path().extension() != ".so") continue;
    CAPTURE(file.path());
    ++plugins;
    const std::map<std::string, fs::path> resolved = resolved_libraries(file.path());
    std::set<std::string> provided;
    for (const std::string& name : needed_libraries(file.path().string())) {
      CAPTURE(name);
      REQUIRE(resolved.count(name) == 1);
      const fs::path& library = resolved.at(name);
      if (!defined.count(library)) defined[library] = dynamic_symbols(library, false);
      provided.insert(defined[library].begin(), defined[library].end());
    }
    std::string missing;
    for (const std::string& symbol : dynamic_symbols(file.path(), true))
      if (!provided.count(symbol)) missing += " " + symbol;
    CHECK_MESSAGE(missing.empty(), "needs, from no library it links:", missing);
  }
  CHECK(plugins >= 14);  // the in-tree plugins (plugins/CMakeLists.txt)
}

TEST_CASE("runpath: check_runpath.sh passes on the build tree and names a file with an empty or relative entry") {
  const std::string script = in_quotes(cfw::test::source_path("scripts/check_runpath.sh"));
  const cfw::test::CommandResult build = cfw::test::run_shell(script + " '" CFW_BUILD_DIR "' 2>&1");
  INFO(build.output);
  CHECK(build.exit_code == 0);
  CHECK(build.output.find("every RPATH/RUNPATH entry is absolute or $ORIGIN-relative") != std::string::npos);

  const fs::path dir = cfw::test::fresh_directory("runpath_bad");
  for (const char* runpath : {"/usr/lib:", "lib", "$ORIGIN/../lib"}) {
    CAPTURE(runpath);
    fs::remove_all(dir / "elf");
    fs::create_directories(dir / "elf");
    const fs::path library = dir / "elf" / "libbad.so";
    cfw::test::write_file(dir / "empty.cpp", "int cfw_empty() { return 0; }\n");
    REQUIRE(cfw::test::run_shell("'" CFW_CXX "' -shared -fPIC -o " + in_quotes(library) + " " + in_quotes(dir / "empty.cpp") +
                                 " '-Wl,-rpath," + runpath + "' -Wl,--enable-new-dtags 2>&1")
                .exit_code == 0);
    const cfw::test::CommandResult r = cfw::test::run_shell(script + " " + in_quotes(dir / "elf") + " 2>&1");
    const bool acceptable = std::string(runpath) == "$ORIGIN/../lib";
    CHECK(r.exit_code == (acceptable ? 0 : 1));
    if (!acceptable) CHECK(r.output.find(library.string() + ": RUNPATH [" + runpath + "]") != std::string::npos);
  }
  fs::remove_all(dir);
}
