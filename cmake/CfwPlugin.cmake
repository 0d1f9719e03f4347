# cfw_add_plugin(<name> KIND model|objective|solver SOURCES <files>... [LIBRARIES <targets>...])
# Builds a hidden-visibility MODULE library named cfw_<kind>_<name>.so, placed and installed in
# the directory where cfw looks for plugins.
function(cfw_add_plugin name)
  cmake_parse_arguments(PLUGIN "" "KIND" "SOURCES;LIBRARIES" ${ARGN})
  if(PLUGIN_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "cfw_add_plugin(${name}): unknown arguments ${PLUGIN_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT PLUGIN_KIND MATCHES "^(model|objective|solver)$")
    message(FATAL_ERROR "cfw_add_plugin(${name}): KIND must be model, objective or solver")
  endif()
  if(NOT PLUGIN_SOURCES)
    message(FATAL_ERROR "cfw_add_plugin(${name}): SOURCES is required")
  endif()
  set(target cfw_${PLUGIN_KIND}_${name})
  add_library(${target} MODULE ${PLUGIN_SOURCES})
  target_link_libraries(${target} PRIVATE cfw::framework ${PLUGIN_LIBRARIES})
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    OUTPUT_NAME ${target}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY ${CFW_PLUGIN_OUTPUT_DIR}
    INSTALL_RPATH "$ORIGIN/../..")
  install(TARGETS ${target} LIBRARY DESTINATION ${CFW_PLUGIN_INSTALL_DIR})
endfunction()
