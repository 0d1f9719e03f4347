#include "paths.hpp"

namespace cfw::test::paths {
const char* const source_dir = CFW_PATH_SOURCE_DIR;
const char* const cli = CFW_PATH_CLI;
const char* const fixture_dir = CFW_PATH_FIXTURE_DIR;
}  // namespace cfw::test::paths
