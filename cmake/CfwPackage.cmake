# Installs libcfw and the CMake package `cfw` (included from framework/CMakeLists.txt, after the
# cfw target). A third party's CMakeLists.txt then needs only
#   find_package(cfw 0.1 REQUIRED)          # cfw::framework, cfw_add_plugin(), cfw_PLUGIN_API_VERSION
#   cfw_add_plugin(my_objective KIND objective SOURCES my_objective.cpp)
# Install layout (relative to the prefix):
#   bin/cfw                      RUNPATH $ORIGIN/../lib: runs without LD_LIBRARY_PATH
#   lib/libcfw.so*               looks for plugins in lib/cfw/plugins beside itself
#   lib/libcfw_conformance.so*   the conformance checks (cfw::conformance), for plugin authors' tests
#   lib/cfw/plugins/*.so         the plugins (cfw_<kind>_<name>.so)
#   include/cfw/*.hpp            the public headers (framework/include/cfw; framework/src/*/*.hpp stay private)
#   lib/cmake/cfw/               cfwConfig.cmake, cfwConfigVersion.cmake, cfwTargets*.cmake, CfwPlugin.cmake
include(CMakePackageConfigHelpers)

set(CFW_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/cfw)
# Plugins and programs built against cfw get C++20 and its headers from the target.
target_compile_features(cfw PUBLIC cxx_std_20)
set_target_properties(cfw PROPERTIES EXPORT_NAME framework)
set_target_properties(cfw_conformance PROPERTIES EXPORT_NAME conformance)

install(TARGETS cfw cfw_conformance EXPORT cfwTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/framework/include/cfw DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp")
install(EXPORT cfwTargets NAMESPACE cfw:: DESTINATION ${CFW_CMAKE_INSTALL_DIR})

# The plugin API version, for find_package users: read from plugin.hpp, the one definition.
file(STRINGS ${PROJECT_SOURCE_DIR}/framework/include/cfw/plugin.hpp CFW_API_LINE
  REGEX "kPluginApiVersion = [0-9]+")
string(REGEX REPLACE ".*kPluginApiVersion = ([0-9]+).*" "\\1" CFW_PLUGIN_API_VERSION "${CFW_API_LINE}")
if(NOT CFW_PLUGIN_API_VERSION MATCHES "^[0-9]+$")
  message(FATAL_ERROR "cannot read kPluginApiVersion from framework/include/cfw/plugin.hpp")
endif()

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/cfwConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/cfwConfig.cmake
  INSTALL_DESTINATION ${CFW_CMAKE_INSTALL_DIR}
  PATH_VARS CMAKE_INSTALL_LIBDIR CMAKE_INSTALL_INCLUDEDIR)
# 0.x: a minor version may change the plugin API, so only the same minor version is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/cfwConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES
  ${PROJECT_BINARY_DIR}/cmake/cfwConfig.cmake
  ${PROJECT_BINARY_DIR}/cmake/cfwConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/CfwPlugin.cmake
  DESTINATION ${CFW_CMAKE_INSTALL_DIR})
