add_executable(cfw_bench cfw_bench.cpp)
target_link_libraries(cfw_bench PRIVATE cfw::internal fmt::fmt nlohmann_json::nlohmann_json)  # the private Regressor
target_compile_definitions(cfw_bench PRIVATE CFW_CLI="$<TARGET_FILE:cfw_cli>" CFW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cfw_bench cfw_cli cfw_model_sevenpoint cfw_model_cloud cfw_objective_rms cfw_solver_ipopt cfw_solver_nlopt)
# Orocos KDL, for the reaction pass against ChainIdSolver_RNE: a bench and test dependency only
# (libcfw never links it); without it cfw_bench times cfw alone.
find_package(orocos_kdl QUIET)
if(orocos_kdl_FOUND)
  target_include_directories(cfw_bench PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(cfw_bench PRIVATE ${orocos_kdl_LIBRARIES})
  target_compile_definitions(cfw_bench PRIVATE CFW_BENCH_KDL)
endif()
