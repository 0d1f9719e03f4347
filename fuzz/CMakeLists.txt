# libFuzzer targets, one per parser (scripts/fuzz.sh builds and runs them; docs/development.md, "Fuzzing").
# Configured with -DCFW_BUILD_FUZZERS=ON and clang, which also builds everything else here with
# ASan, UBSan and libFuzzer's coverage (top-level CMakeLists.txt).
set(CFW_APP_DIR ${PROJECT_SOURCE_DIR}/apps/cfw)

function(cfw_fuzzer name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE cfw::framework fmt::fmt)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CFW_APP_DIR})
  target_compile_definitions(${name} PRIVATE CFW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

cfw_fuzzer(fuzz_robot_yaml)
cfw_fuzzer(fuzz_urdf)
cfw_fuzzer(fuzz_trajectory_yaml)
cfw_fuzzer(fuzz_trajectory_csv)
cfw_fuzzer(fuzz_options)
cfw_fuzzer(fuzz_plot_csv ${CFW_APP_DIR}/plot.cpp)
cfw_fuzzer(fuzz_case_file ${CFW_APP_DIR}/bench.cpp ${CFW_APP_DIR}/plot.cpp ${CFW_APP_DIR}/outputs.cpp)
target_link_libraries(fuzz_case_file PRIVATE yaml-cpp nlohmann_json::nlohmann_json CLI11::CLI11)
add_dependencies(fuzz_case_file cfw_model_sevenpoint cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt)
