# One doctest executable per component; each is one CTest test.
add_library(cfw_test_main STATIC main.cpp)
target_link_libraries(cfw_test_main PUBLIC doctest::doctest cfw::framework fmt::fmt)
target_compile_definitions(cfw_test_main PUBLIC
  CFW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CFW_CLI="$<TARGET_FILE:cfw_cli>"
  CFW_FIXTURE_DIR="${CMAKE_CURRENT_BINARY_DIR}/fixtures")

# Test plugins, each in a directory of its own under fixtures/:
#   cfw_fixture_plugin(<fixture> DIR <dir> [KIND model|objective|solver] [NAME <name>] [SOURCE <file>] [DEFINE <macro>])
# builds fixtures/<fixture>.cpp (or SOURCE) into fixtures/<dir>/cfw_<kind>_<name>.so (name: the
# fixture's unless NAME), with CFW_FIXTURE_NAME="<name>" and DEFINE defined.
function(cfw_fixture_plugin fixture)
  cmake_parse_arguments(FIXTURE "" "DIR;KIND;NAME;SOURCE;DEFINE" "" ${ARGN})
  if(FIXTURE_UNPARSED_ARGUMENTS OR NOT FIXTURE_DIR)
    message(FATAL_ERROR "cfw_fixture_plugin(${fixture}): needs DIR; unknown arguments ${FIXTURE_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT FIXTURE_KIND)
    set(FIXTURE_KIND model)
  endif()
  if(NOT FIXTURE_NAME)
    set(FIXTURE_NAME ${fixture})
  endif()
  if(NOT FIXTURE_SOURCE)
    set(FIXTURE_SOURCE ${fixture}.cpp)
  endif()
  add_library(fixture_${fixture} MODULE fixtures/${FIXTURE_SOURCE})
  target_link_libraries(fixture_${fixture} PRIVATE cfw::framework)
  target_compile_definitions(fixture_${fixture} PRIVATE CFW_FIXTURE_NAME="${FIXTURE_NAME}" ${FIXTURE_DEFINE})
  set_target_properties(fixture_${fixture} PROPERTIES PREFIX "" OUTPUT_NAME cfw_${FIXTURE_KIND}_${FIXTURE_NAME}
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fixtures/${FIXTURE_DIR} CXX_VISIBILITY_PRESET hidden
    INSTALL_RPATH ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR})
endfunction()
cfw_fixture_plugin(wrong_api DIR wrong_api)
cfw_fixture_plugin(no_descriptor DIR no_descriptor)
cfw_fixture_plugin(override DIR override NAME sevenpoint)
cfw_fixture_plugin(bounds_only DIR bounds_only KIND solver)
cfw_fixture_plugin(spoof DIR spoof KIND solver NAME fakeipopt)
# Plugins that end or crash the process while they are loaded, and one whose info() throws an int.
foreach(fault exit segv abort info_throws)
  string(TOUPPER ${fault} macro)
  cfw_fixture_plugin(loading_${fault} DIR loading NAME ${fault} SOURCE loading_fault.cpp DEFINE LOADING_FAULT_${macro})
endforeach()
# A plugin file that others may change (group-writable, as the build makes it): refused unless allowed.
cfw_fixture_plugin(untrusted DIR untrusted SOURCE named_model.cpp)
add_custom_command(TARGET fixture_untrusted POST_BUILD COMMAND chmod g+w $<TARGET_FILE:fixture_untrusted>)
set(cfw_loading_fixtures fixture_loading_exit fixture_loading_segv fixture_loading_abort fixture_loading_info_throws
  fixture_spoof fixture_untrusted)

foreach(component options robot urdf trajectory dynamics model objective plugins optimization certificate cli plot
    bad_inputs)
  add_executable(test_${component} test_${component}.cpp)
  target_link_libraries(test_${component} PRIVATE cfw_test_main)
  add_test(NAME ${component} COMMAND test_${component})
endforeach()
target_link_libraries(test_optimization PRIVATE nlohmann_json::nlohmann_json)
target_link_libraries(test_cli PRIVATE nlohmann_json::nlohmann_json)
target_link_libraries(test_urdf PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_urdf cfw_cli cfw_model_sevenpoint cfw_objective_rms cfw_solver_ipopt)
target_link_libraries(test_plot PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_plugins fixture_wrong_api fixture_no_descriptor fixture_override ${cfw_loading_fixtures}
  cfw_model_sevenpoint cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt)
add_dependencies(test_cli cfw_cli fixture_wrong_api fixture_no_descriptor ${cfw_loading_fixtures} cfw_model_sevenpoint
  cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt)
add_dependencies(test_bad_inputs cfw_cli ${cfw_loading_fixtures} cfw_model_sevenpoint cfw_model_cloud cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt)
add_dependencies(test_plot cfw_cli cfw_model_sevenpoint cfw_objective_rms cfw_solver_ipopt)
add_dependencies(test_optimization cfw_model_sevenpoint cfw_objective_rms cfw_objective_max cfw_solver_ipopt cfw_solver_nlopt
  fixture_bounds_only)
add_dependencies(test_objective cfw_model_sevenpoint cfw_objective_rms)
add_dependencies(test_certificate cfw_cli cfw_model_sevenpoint cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt
  fixture_wrong_certificate)

# Output files: OutputTransaction, outputs that are inputs, roll-back, signals (test_outputs.cpp).
add_executable(test_outputs test_outputs.cpp)
target_link_libraries(test_outputs PRIVATE cfw_test_main nlohmann_json::nlohmann_json)
add_test(NAME outputs COMMAND test_outputs)
add_dependencies(test_outputs cfw_cli cfw_model_sevenpoint cfw_model_cloud cfw_objective_rms cfw_solver_ipopt)

# Cross-checks of the reactions: against Orocos KDL (a test-only dependency; libcfw never links
# it) and against closed forms and momentum balance.
find_package(orocos_kdl REQUIRED)
add_executable(test_kdl test_kdl.cpp)
target_include_directories(test_kdl PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(test_kdl PRIVATE cfw_test_main ${orocos_kdl_LIBRARIES})
add_test(NAME kdl COMMAND test_kdl)
add_executable(test_closed_form test_closed_form.cpp)
target_link_libraries(test_closed_form PRIVATE cfw_test_main)
add_test(NAME closed_form COMMAND test_closed_form)

# The model plugins beyond sevenpoint (eightpoint, fourpoint, cloud, counterweight).
add_executable(test_models test_models.cpp)
target_link_libraries(test_models PRIVATE cfw_test_main)
add_test(NAME models COMMAND test_models)
add_dependencies(test_models cfw_cli cfw_model_sevenpoint cfw_model_eightpoint cfw_model_fourpoint cfw_model_cloud
  cfw_model_counterweight cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt)

# The SDK's conformance checks (cfw/conformance.hpp) on every in-tree plugin and on broken fixtures.
cfw_fixture_plugin(wrong_gradient DIR broken KIND objective)
cfw_fixture_plugin(wrong_sizes DIR broken)
cfw_fixture_plugin(short_x DIR broken KIND solver)
cfw_fixture_plugin(wrong_certificate DIR wrong_certificate KIND objective)
add_executable(test_conformance test_conformance.cpp)
target_link_libraries(test_conformance PRIVATE cfw_test_main)
add_test(NAME conformance COMMAND test_conformance)
get_property(cfw_plugin_targets GLOBAL PROPERTY CFW_PLUGIN_TARGETS)
add_dependencies(test_conformance ${cfw_plugin_targets}
  fixture_wrong_gradient fixture_wrong_sizes fixture_short_x fixture_bounds_only fixture_wrong_certificate
  fixture_never_settles)

# cfw bench end to end (the default case set uses these plugins).
add_executable(test_bench test_bench.cpp)
target_link_libraries(test_bench PRIVATE cfw_test_main nlohmann_json::nlohmann_json)
add_test(NAME bench COMMAND test_bench)
add_dependencies(test_bench cfw_cli cfw_model_sevenpoint cfw_model_eightpoint cfw_model_fourpoint cfw_model_cloud
  cfw_model_counterweight cfw_objective_rms cfw_objective_torque cfw_objective_sum cfw_solver_ipopt cfw_solver_nlopt)

# The objective plugins beyond rms (torque, harmonic, max, sum).
add_executable(test_objectives test_objectives.cpp)
target_link_libraries(test_objectives PRIVATE cfw_test_main)
add_test(NAME objectives COMMAND test_objectives)
add_dependencies(test_objectives cfw_cli cfw_model_sevenpoint cfw_objective_rms cfw_objective_torque cfw_objective_harmonic
  cfw_objective_max cfw_objective_sum cfw_solver_ipopt cfw_solver_nlopt)

# Evaluation::direct (framework/src/direct.cpp) against the regressor path.
add_executable(test_direct test_direct.cpp)
target_link_libraries(test_direct PRIVATE cfw_test_main nlohmann_json::nlohmann_json)
add_test(NAME direct COMMAND test_direct)
add_dependencies(test_direct cfw_cli cfw_model_sevenpoint cfw_objective_rms cfw_objective_torque cfw_solver_ipopt
  cfw_solver_nlopt)

# Constraint screening (Objective::update_working_set) with the max objective.
add_executable(test_screening test_screening.cpp)
target_link_libraries(test_screening PRIVATE cfw_test_main)
add_test(NAME screening COMMAND test_screening)
cfw_fixture_plugin(never_settles DIR never_settles KIND objective)
add_dependencies(test_screening cfw_model_sevenpoint cfw_objective_max cfw_solver_ipopt cfw_solver_nlopt
  fixture_never_settles)

# The command line at the terminal and for scripts (determinism, progress, help, describe, atomic outputs).
add_executable(test_terminal test_terminal.cpp)
target_link_libraries(test_terminal PRIVATE cfw_test_main nlohmann_json::nlohmann_json)
add_test(NAME terminal COMMAND test_terminal)
add_dependencies(test_terminal cfw_cli cfw_model_sevenpoint cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt)

# The model x objective matrix on the PUMA: both solvers, the certificate, direct re-evaluation.
add_executable(test_matrix test_matrix.cpp)
target_link_libraries(test_matrix PRIVATE cfw_test_main)
add_test(NAME matrix COMMAND test_matrix)
add_dependencies(test_matrix cfw_model_sevenpoint cfw_model_eightpoint cfw_model_fourpoint cfw_model_cloud
  cfw_model_counterweight cfw_objective_rms cfw_objective_torque cfw_objective_harmonic cfw_objective_max
  cfw_objective_sum cfw_solver_ipopt cfw_solver_nlopt)

# Every solver x objective x nonnegative on the paper's problem: exit 0 only when certified.
add_executable(test_sweep test_sweep.cpp)
target_link_libraries(test_sweep PRIVATE cfw_test_main)
add_test(NAME sweep COMMAND test_sweep)
add_dependencies(test_sweep cfw_model_sevenpoint cfw_objective_rms cfw_objective_torque cfw_objective_harmonic
  cfw_objective_max cfw_objective_sum cfw_solver_ipopt cfw_solver_nlopt)

# Plugins that misbehave on request (fixtures/faults.hpp), and the kernel's answers to them.
cfw_fixture_plugin(faulty_model DIR faults NAME faulty)
cfw_fixture_plugin(faulty_objective DIR faults KIND objective NAME faulty)
cfw_fixture_plugin(faulty_solver DIR faults KIND solver NAME faulty)
add_executable(test_faults test_faults.cpp)
target_link_libraries(test_faults PRIVATE cfw_test_main)
add_test(NAME faults COMMAND test_faults)
add_dependencies(test_bench fixture_faulty_model fixture_faulty_solver)
cfw_fixture_plugin(mumps_a DIR shared_state KIND solver)
cfw_fixture_plugin(mumps_b DIR shared_state KIND solver)
add_dependencies(test_bench fixture_mumps_a fixture_mumps_b)
add_dependencies(test_faults cfw_cli fixture_faulty_model fixture_faulty_objective fixture_faulty_solver
  cfw_model_sevenpoint cfw_objective_rms cfw_objective_max cfw_solver_ipopt cfw_solver_nlopt)

# The example commands and outputs of README.md and docs/ (```console blocks) against the real CLI; docs/plugins.md's option tables.
add_executable(test_readme test_readme.cpp)
target_link_libraries(test_readme PRIVATE cfw_test_main)
add_test(NAME readme COMMAND test_readme)
add_dependencies(test_readme cfw_cli ${cfw_plugin_targets})

# RUNPATHs: no binary of the build tree searches the current directory (scripts/check_runpath.sh).
add_library(fixture_hijack SHARED fixtures/hijack.cpp)
set_target_properties(fixture_hijack PROPERTIES OUTPUT_NAME hijack LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fixtures/hijack)
add_executable(test_runpath test_runpath.cpp)
target_link_libraries(test_runpath PRIVATE cfw_test_main)
target_compile_definitions(test_runpath PRIVATE CFW_BUILD_DIR="${PROJECT_BINARY_DIR}" CFW_CXX="${CMAKE_CXX_COMPILER}"
  CFW_HIJACK_LIBRARY="$<TARGET_FILE:fixture_hijack>")
add_test(NAME runpath COMMAND test_runpath)
add_dependencies(test_runpath cfw_cli fixture_hijack ${cfw_plugin_targets})
