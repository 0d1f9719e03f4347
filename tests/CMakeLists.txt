# One doctest executable per component; each is one CTest test.
add_library(cfw_test_main STATIC main.cpp)
target_link_libraries(cfw_test_main PUBLIC doctest::doctest cfw::framework fmt::fmt)
target_compile_definitions(cfw_test_main PUBLIC
  CFW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CFW_CLI="$<TARGET_FILE:cfw_cli>"
  CFW_FIXTURE_DIR="${CMAKE_CURRENT_BINARY_DIR}/fixtures")

# Plugins that must be refused, each in a directory of its own.
function(cfw_fixture_plugin name dir)
  set(kind model)
  if(ARGC GREATER 2)
    set(kind ${ARGV2})
  endif()
  add_library(fixture_${name} MODULE fixtures/${name}.cpp)
  target_link_libraries(fixture_${name} PRIVATE cfw::framework)
  set_target_properties(fixture_${name} PROPERTIES PREFIX "" OUTPUT_NAME cfw_${kind}_${name}
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fixtures/${dir} CXX_VISIBILITY_PRESET hidden)
endfunction()
cfw_fixture_plugin(wrong_api wrong_api)
cfw_fixture_plugin(no_descriptor no_descriptor)
cfw_fixture_plugin(twin_a duplicate)
cfw_fixture_plugin(twin_b duplicate)
cfw_fixture_plugin(override override)
cfw_fixture_plugin(bounds_only bounds_only solver)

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
add_dependencies(test_plugins fixture_wrong_api fixture_no_descriptor fixture_twin_a fixture_twin_b fixture_override
  cfw_model_sevenpoint cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt)
add_dependencies(test_cli cfw_cli fixture_wrong_api fixture_no_descriptor fixture_twin_a fixture_twin_b)
add_dependencies(test_bad_inputs cfw_cli cfw_model_sevenpoint cfw_model_cloud cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt)
add_dependencies(test_plot cfw_cli cfw_model_sevenpoint cfw_objective_rms cfw_solver_ipopt)
add_dependencies(test_optimization cfw_model_sevenpoint cfw_objective_rms cfw_objective_max cfw_solver_ipopt cfw_solver_nlopt
  fixture_bounds_only)
add_dependencies(test_objective cfw_model_sevenpoint cfw_objective_rms)
add_dependencies(test_certificate cfw_cli cfw_model_sevenpoint cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt
  fixture_wrong_certificate)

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
cfw_fixture_plugin(wrong_gradient broken objective)
cfw_fixture_plugin(wrong_sizes broken model)
cfw_fixture_plugin(short_x broken solver)
cfw_fixture_plugin(wrong_certificate wrong_certificate objective)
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
cfw_fixture_plugin(never_settles never_settles objective)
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
cfw_fixture_plugin(faulty_model faults model)
cfw_fixture_plugin(faulty_objective faults objective)
cfw_fixture_plugin(faulty_solver faults solver)
add_executable(test_faults test_faults.cpp)
target_link_libraries(test_faults PRIVATE cfw_test_main)
add_test(NAME faults COMMAND test_faults)
add_dependencies(test_bench fixture_faulty_model fixture_faulty_solver)
add_dependencies(test_faults cfw_cli fixture_faulty_model fixture_faulty_objective fixture_faulty_solver
  cfw_model_sevenpoint cfw_objective_rms cfw_objective_max cfw_solver_ipopt cfw_solver_nlopt)

# The README's example commands and their outputs (```console blocks) against the real CLI.
add_executable(test_readme test_readme.cpp)
target_link_libraries(test_readme PRIVATE cfw_test_main)
add_test(NAME readme COMMAND test_readme)
add_dependencies(test_readme cfw_cli ${cfw_plugin_targets})
