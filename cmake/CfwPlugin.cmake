# cfw_add_plugin(<name> KIND model|objective|solver SOURCES <files>... [LIBRARIES <targets>...])
# Builds a hidden-visibility MODULE library named cfw_<kind>_<name>.so linked to cfw::framework
# and fmt::fmt (only the descriptor that CFW_EXPORT_* defines is exported), placed and installed where cfw
# looks for plugins. The one definition: the in-tree plugins (plugins/CMakeLists.txt) and
# third-party plugins (find_package(cfw) installs this file beside cfwConfig.cmake) use it alike.
#   CFW_PLUGIN_OUTPUT_DIR   build directory of the .so (default <build>/<libdir>/cfw/plugins, so
#                           CFW_PLUGIN_PATH=<build>/<libdir>/cfw/plugins runs it uninstalled)
#   CFW_PLUGIN_INSTALL_DIR  install directory (default <libdir>/cfw/plugins under the installing
#                           project's CMAKE_INSTALL_PREFIX; cfw searches it when that prefix is
#                           cfw's own, otherwise point cfw at it with CFW_PLUGIN_PATH or --plugin-path)
#   CFW_PLUGIN_ALLOW_UNDEFINED  ON: link without -z defs (clang's sanitizer runtimes, linked into
#                           executables only, leave their symbols undefined in a plugin)
include(GNUInstallDirs)

function(cfw_add_plugin name)
  cmake_parse_arguments(PLUGIN "" "KIND" "SOURCES;LIBRARIES" ${ARGN})
  if(PLUGIN_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "cfw_add_plugin(${name}): unknown arguments ${PLUGIN_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT name MATCHES "^[a-z][a-z0-9_]*$")
    message(FATAL_ERROR "cfw_add_plugin(${name}): a name is a lower-case letter, then lower-case letters, digits and _")
  endif()
  if(NOT PLUGIN_KIND MATCHES "^(model|objective|solver)$")
    message(FATAL_ERROR "cfw_add_plugin(${name}): KIND must be model, objective or solver")
  endif()
  if(NOT PLUGIN_SOURCES)
    message(FATAL_ERROR "cfw_add_plugin(${name}): SOURCES is required")
  endif()
  if(NOT TARGET cfw::framework OR NOT TARGET fmt::fmt)
    message(FATAL_ERROR "cfw_add_plugin(${name}): no target cfw::framework or fmt::fmt; call find_package(cfw) first")
  endif()
  set(output_dir ${CFW_PLUGIN_OUTPUT_DIR})
  if(NOT output_dir)
    set(output_dir ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cfw/plugins)
  endif()
  set(install_dir ${CFW_PLUGIN_INSTALL_DIR})
  if(NOT install_dir)
    set(install_dir ${CMAKE_INSTALL_LIBDIR}/cfw/plugins)
  endif()
  # Installed in <prefix>/<libdir>/cfw/plugins, libcfw is two levels up; a third party's plugin
  # also records the libdir of the cfw it was built against (cfw_LIBRARY_DIR, from cfwConfig).
  set(rpath "$ORIGIN/../..")
  if(cfw_LIBRARY_DIR)
    list(APPEND rpath ${cfw_LIBRARY_DIR})
  endif()

  set(target cfw_${PLUGIN_KIND}_${name})
  add_library(${target} MODULE ${PLUGIN_SOURCES})
  # fmt is libcfw's private dependency: a plugin that formats links it itself.
  target_link_libraries(${target} PRIVATE cfw::framework fmt::fmt ${PLUGIN_LIBRARIES})
  # Every symbol a plugin uses comes from a library it links (-z defs), never from one that libcfw
  # happens to load.
  if(NOT CFW_PLUGIN_ALLOW_UNDEFINED)
    target_link_options(${target} PRIVATE LINKER:-z,defs)
  endif()
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    SUFFIX ".so"
    OUTPUT_NAME ${target}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY ${output_dir}
    INSTALL_RPATH "${rpath}"
    # The build tree has the installed layout: link with the install RUNPATH, so that CMake does
    # not pad the build one with ':' (an empty entry is the current directory).
    BUILD_WITH_INSTALL_RPATH ON)
  install(TARGETS ${target} LIBRARY DESTINATION ${install_dir})
  # Every plugin target of this project, e.g. for tests that need them all built.
  set_property(GLOBAL APPEND PROPERTY CFW_PLUGIN_TARGETS ${target})
endfunction()
