// The build's paths for the tests. They are defined once, in paths.cpp, which is compiled with the
// clone's absolute paths; every other test file is then compiled the same in every clone, so a new
// clone (CI) finds them in the compiler cache. cfw_test_main includes this file in every test file.
#pragma once

namespace cfw::test::paths {
extern const char* const source_dir;   // the source tree
extern const char* const cli;          // the cfw executable
extern const char* const fixture_dir;  // the test plugins, one directory each
}  // namespace cfw::test::paths

#define CFW_SOURCE_DIR ::cfw::test::paths::source_dir
#define CFW_CLI ::cfw::test::paths::cli
#define CFW_FIXTURE_DIR ::cfw::test::paths::fixture_dir
