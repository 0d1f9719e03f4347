add_executable(cfw_bench cfw_bench.cpp)
target_link_libraries(cfw_bench PRIVATE cfw::framework fmt::fmt)
target_compile_definitions(cfw_bench PRIVATE CFW_CLI="$<TARGET_FILE:cfw_cli>")
add_dependencies(cfw_bench cfw_cli cfw_model_sevenpoint cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt)
