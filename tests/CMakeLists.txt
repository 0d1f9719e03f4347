# One doctest executable per suite, named by layer: unit_* (the kernel's parts), plugins_* (the in-tree
# plugins), crosscheck_* (results against independent computations), cli_* (the cfw command line and
# the documentation it must match). Each is one CTest test of the same name.
# The build's paths reach the tests through paths.hpp, defined in paths.cpp alone, so that the other
# test files compile the same in every clone (a compiler-cache hit in CI).
# Tests may include the kernel's private headers (cfw::internal, framework/CMakeLists.txt).
add_library(cfw_test_main STATIC main.cpp paths.cpp)
target_link_libraries(cfw_test_main PUBLIC doctest::doctest cfw::internal fmt::fmt)
target_compile_options(cfw_test_main PUBLIC "SHELL:-include ${CMAKE_CURRENT_SOURCE_DIR}/paths.hpp")
set_source_files_properties(paths.cpp PROPERTIES COMPILE_DEFINITIONS
  "CFW_PATH_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";CFW_PATH_CLI=\"$<TARGET_FILE:cfw_cli>\";CFW_PATH_FIXTURE_DIR=\"${CMAKE_CURRENT_BINARY_DIR}/fixtures\"")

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

foreach(suite unit_options unit_robot unit_urdf unit_geometry unit_trajectory unit_dynamics plugins_sevenpoint plugins_rms
    unit_plugin_loading unit_optimization unit_certificate cli_commands cli_plot cli_bad_inputs unit_reduction)
  add_executable(${suite} ${suite}.cpp)
  target_link_libraries(${suite} PRIVATE cfw_test_main)
  add_test(NAME ${suite} COMMAND ${suite})
endforeach()
target_link_libraries(unit_optimization PRIVATE nlohmann_json::nlohmann_json)
# The kernel's layers (docs/development.md, "Layers"): dynamics sees its own headers, not those above.
add_test(NAME unit_layers COMMAND ${CMAKE_COMMAND} "-DCOMPILER=${CMAKE_CXX_COMPILER}"
  "-DINCLUDES=$<JOIN:$<TARGET_PROPERTY:cfw_dynamics,INCLUDE_DIRECTORIES>,|>" -DOWN=dynamics.hpp
  -DABOVE=model.hpp|problem.hpp|plugin.hpp|certificate.hpp|registry.hpp|optimization.hpp|conformance.hpp
  -P ${CMAKE_CURRENT_SOURCE_DIR}/layers.cmake)
target_link_libraries(cli_commands PRIVATE nlohmann_json::nlohmann_json)
target_link_libraries(unit_urdf PRIVATE nlohmann_json::nlohmann_json)
target_link_libraries(unit_robot PRIVATE yaml-cpp)  # cfw/yaml.hpp, tested directly
add_dependencies(unit_urdf cfw_cli cfw_model_sevenpoint cfw_objective_rms cfw_solver_ipopt)
target_link_libraries(cli_plot PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(unit_plugin_loading fixture_wrong_api fixture_no_descriptor fixture_override ${cfw_loading_fixtures}
  cfw_model_sevenpoint cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt)
add_dependencies(cli_commands cfw_cli fixture_wrong_api fixture_no_descriptor ${cfw_loading_fixtures} cfw_model_sevenpoint
  cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt)
add_dependencies(cli_bad_inputs cfw_cli ${cfw_loading_fixtures} cfw_model_sevenpoint cfw_model_cloud cfw_model_density cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt)
add_dependencies(cli_plot cfw_cli cfw_model_sevenpoint cfw_objective_rms cfw_solver_ipopt)
add_dependencies(unit_optimization cfw_model_sevenpoint cfw_objective_rms cfw_objective_max cfw_solver_ipopt cfw_solver_nlopt
  fixture_bounds_only)
add_dependencies(plugins_rms cfw_model_sevenpoint cfw_objective_rms)
add_dependencies(unit_certificate cfw_cli cfw_model_sevenpoint cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt
  fixture_wrong_certificate)

# Output files: OutputTransaction, outputs that are inputs, roll-back, signals (cli_outputs.cpp).
add_executable(cli_outputs cli_outputs.cpp)
target_link_libraries(cli_outputs PRIVATE cfw_test_main nlohmann_json::nlohmann_json)
add_test(NAME cli_outputs COMMAND cli_outputs)
add_dependencies(cli_outputs cfw_cli cfw_model_sevenpoint cfw_model_cloud cfw_objective_rms cfw_solver_ipopt
  fixture_faulty_solver)

# Cross-checks of the reactions: against Orocos KDL (a test-only dependency; libcfw never links
# it) and against closed forms and momentum balance.
find_package(orocos_kdl REQUIRED)
add_executable(crosscheck_kdl crosscheck_kdl.cpp)
target_include_directories(crosscheck_kdl PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(crosscheck_kdl PRIVATE cfw_test_main ${orocos_kdl_LIBRARIES})
add_test(NAME crosscheck_kdl COMMAND crosscheck_kdl)
add_executable(crosscheck_closed_form crosscheck_closed_form.cpp)
target_link_libraries(crosscheck_closed_form PRIVATE cfw_test_main)
add_test(NAME crosscheck_closed_form COMMAND crosscheck_closed_form)

# The model plugins beyond sevenpoint (eightpoint, fourpoint, cloud, counterweight).
add_executable(plugins_models plugins_models.cpp)
target_link_libraries(plugins_models PRIVATE cfw_test_main)
add_test(NAME plugins_models COMMAND plugins_models)
add_dependencies(plugins_models cfw_cli cfw_model_sevenpoint cfw_model_eightpoint cfw_model_fourpoint cfw_model_cloud
  cfw_model_counterweight cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt)

# The SDK's conformance checks (cfw/conformance.hpp) on every in-tree plugin and on broken fixtures.
cfw_fixture_plugin(wrong_gradient DIR broken KIND objective)
cfw_fixture_plugin(wrong_sizes DIR broken)
cfw_fixture_plugin(short_x DIR broken KIND solver)
cfw_fixture_plugin(wrong_certificate DIR wrong_certificate KIND objective)
add_executable(plugins_conformance plugins_conformance.cpp)
target_link_libraries(plugins_conformance PRIVATE cfw_test_main cfw::conformance)
add_test(NAME plugins_conformance COMMAND plugins_conformance)
get_property(cfw_plugin_targets GLOBAL PROPERTY CFW_PLUGIN_TARGETS)
add_dependencies(plugins_conformance ${cfw_plugin_targets}
  fixture_wrong_gradient fixture_wrong_sizes fixture_short_x fixture_bounds_only fixture_wrong_certificate
  fixture_never_settles)

# cfw bench end to end (the default case set uses these plugins).
add_executable(cli_bench cli_bench.cpp)
target_link_libraries(cli_bench PRIVATE cfw_test_main nlohmann_json::nlohmann_json)
add_test(NAME cli_bench COMMAND cli_bench)
add_dependencies(cli_bench cfw_cli cfw_model_sevenpoint cfw_model_eightpoint cfw_model_fourpoint cfw_model_cloud
  cfw_model_counterweight cfw_objective_rms cfw_objective_torque cfw_objective_sum cfw_solver_ipopt cfw_solver_nlopt)

# The objective plugins beyond rms (torque, harmonic, max, sum).
add_executable(plugins_objectives plugins_objectives.cpp)
target_link_libraries(plugins_objectives PRIVATE cfw_test_main)
add_test(NAME plugins_objectives COMMAND plugins_objectives)
add_dependencies(plugins_objectives cfw_cli cfw_model_sevenpoint cfw_objective_rms cfw_objective_torque cfw_objective_harmonic
  cfw_objective_max cfw_objective_sum cfw_solver_ipopt cfw_solver_nlopt)

# Evaluation::direct (framework/src/optimization/direct.cpp) against the regressor path.
add_executable(crosscheck_direct crosscheck_direct.cpp)
target_link_libraries(crosscheck_direct PRIVATE cfw_test_main nlohmann_json::nlohmann_json)
add_test(NAME crosscheck_direct COMMAND crosscheck_direct)
add_dependencies(crosscheck_direct cfw_cli cfw_model_sevenpoint cfw_objective_rms cfw_objective_torque cfw_solver_ipopt
  cfw_solver_nlopt)

# Constraint screening (Objective::update_working_set) with the max objective.
add_executable(unit_screening unit_screening.cpp)
target_link_libraries(unit_screening PRIVATE cfw_test_main)
add_test(NAME unit_screening COMMAND unit_screening)
cfw_fixture_plugin(never_settles DIR never_settles KIND objective)
add_dependencies(unit_screening cfw_model_sevenpoint cfw_objective_max cfw_solver_ipopt cfw_solver_nlopt
  fixture_never_settles)

# The command line at the terminal and for scripts (determinism, progress, help, describe, atomic outputs).
add_executable(cli_terminal cli_terminal.cpp)
target_link_libraries(cli_terminal PRIVATE cfw_test_main nlohmann_json::nlohmann_json)
add_test(NAME cli_terminal COMMAND cli_terminal)
add_dependencies(cli_terminal cfw_cli cfw_model_sevenpoint cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt)

# The model x objective matrix on the PUMA: both solvers, the certificate, direct re-evaluation.
add_executable(crosscheck_matrix crosscheck_matrix.cpp)
target_link_libraries(crosscheck_matrix PRIVATE cfw_test_main)
add_test(NAME crosscheck_matrix COMMAND crosscheck_matrix)
add_dependencies(crosscheck_matrix cfw_model_sevenpoint cfw_model_eightpoint cfw_model_fourpoint cfw_model_cloud
  cfw_model_counterweight cfw_objective_rms cfw_objective_torque cfw_objective_harmonic cfw_objective_max
  cfw_objective_sum cfw_solver_ipopt cfw_solver_nlopt)

# Every solver x objective x nonnegative on the paper's problem: exit 0 only when certified.
add_executable(crosscheck_sweep crosscheck_sweep.cpp)
target_link_libraries(crosscheck_sweep PRIVATE cfw_test_main)
add_test(NAME crosscheck_sweep COMMAND crosscheck_sweep)
add_dependencies(crosscheck_sweep cfw_model_sevenpoint cfw_objective_rms cfw_objective_torque cfw_objective_harmonic
  cfw_objective_max cfw_objective_sum cfw_solver_ipopt cfw_solver_nlopt)

# Plugins that misbehave on request (fixtures/faults.hpp), and the kernel's answers to them.
cfw_fixture_plugin(faulty_model DIR faults NAME faulty)
cfw_fixture_plugin(faulty_objective DIR faults KIND objective NAME faulty)
cfw_fixture_plugin(faulty_solver DIR faults KIND solver NAME faulty)
add_executable(unit_faults unit_faults.cpp)
target_link_libraries(unit_faults PRIVATE cfw_test_main)
add_test(NAME unit_faults COMMAND unit_faults)
add_dependencies(cli_bench fixture_faulty_model fixture_faulty_solver)
cfw_fixture_plugin(mumps_a DIR shared_state KIND solver)
cfw_fixture_plugin(mumps_b DIR shared_state KIND solver)
add_dependencies(cli_bench fixture_mumps_a fixture_mumps_b)
add_dependencies(unit_faults cfw_cli fixture_faulty_model fixture_faulty_objective fixture_faulty_solver
  cfw_model_sevenpoint cfw_objective_rms cfw_objective_max cfw_solver_ipopt cfw_solver_nlopt)

# The example commands and outputs of README.md and docs/ (```console blocks) against the real CLI; docs/plugins.md's option tables.
add_executable(cli_docs cli_docs.cpp)
target_link_libraries(cli_docs PRIVATE cfw_test_main)
add_test(NAME cli_docs COMMAND cli_docs)
add_dependencies(cli_docs cfw_cli ${cfw_plugin_targets})

# RUNPATHs: no binary of the build tree searches the current directory (scripts/check_runpath.sh).
add_library(fixture_hijack SHARED fixtures/hijack.cpp)
set_target_properties(fixture_hijack PROPERTIES OUTPUT_NAME hijack LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fixtures/hijack)
add_executable(cli_runpath cli_runpath.cpp)
target_link_libraries(cli_runpath PRIVATE cfw_test_main)
target_compile_definitions(cli_runpath PRIVATE CFW_BUILD_DIR="${PROJECT_BINARY_DIR}" CFW_CXX="${CMAKE_CXX_COMPILER}"
  CFW_HIJACK_LIBRARY="$<TARGET_FILE:fixture_hijack>")
add_test(NAME cli_runpath COMMAND cli_runpath)
add_dependencies(cli_runpath cfw_cli fixture_hijack ${cfw_plugin_targets})

# The density model: its parametrisation, optima against eightpoint, and every file a run writes
# (the written URDF through MuJoCo's compiler: test-only use of libmujoco).
add_executable(plugins_density plugins_density.cpp)
target_link_libraries(plugins_density PRIVATE cfw_test_main nlohmann_json::nlohmann_json cfw_mujoco)
add_test(NAME plugins_density COMMAND plugins_density)
add_dependencies(plugins_density cfw_cli cfw_model_density cfw_model_eightpoint cfw_objective_rms cfw_solver_ipopt)

# The CLI's pieces in process, linked from cfw_cli_lib: exit codes, JSON writers, the command line,
# cfw bench's plan, jobs and profiles.
add_executable(cli_library cli_library.cpp)
target_link_libraries(cli_library PRIVATE cfw_test_main cfw_cli_lib)
add_test(NAME cli_library COMMAND cli_library)
add_dependencies(cli_library cfw_model_sevenpoint cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt)

# The longest suites first, so that `ctest -j2` in a fresh build tree (no CTestCostData.txt yet:
# CI) does not start one of them last on an otherwise idle core. The costs are their Release
# seconds on the 2-core machine (commits 54f4395 and, for plugins_models, this merge), plugins_density and cli_bad_inputs raised for
# their sanitizer times (100 s, 53 s); ctest orders by them, nothing else reads them.
set_tests_properties(crosscheck_matrix PROPERTIES COST 66)
set_tests_properties(plugins_objectives PROPERTIES COST 55)
set_tests_properties(crosscheck_sweep PROPERTIES COST 46)
set_tests_properties(unit_optimization PROPERTIES COST 27)
set_tests_properties(cli_bench PROPERTIES COST 23)
set_tests_properties(unit_screening PROPERTIES COST 22)
set_tests_properties(plugins_models PROPERTIES COST 66)
set_tests_properties(plugins_density PROPERTIES COST 60)
set_tests_properties(cli_bad_inputs PROPERTIES COST 40)
set_tests_properties(unit_faults PROPERTIES COST 13)
