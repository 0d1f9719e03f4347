# The command line as a library (cfw_cli_lib: the commands, reports, figures, outputs and cfw bench),
# and the cfw executable, main.cpp, linking it; the fuzz targets and tests link the library too.
add_library(cfw_cli_lib STATIC
  commands.cpp run_command.cpp inputs.cpp exit_codes.cpp report.cpp summary_json.cpp outputs.cpp density_output.cpp
  plot.cpp plot_options.cpp
  # cfw bench: case file and job plan, running the jobs, MPI, performance profiles, outputs
  bench/bench.cpp bench/case_file.cpp bench/plan.cpp bench/jobs.cpp bench/cluster.cpp bench/profiles.cpp
  bench/results.cpp)
target_include_directories(cfw_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cfw_cli_lib PUBLIC cfw::framework fmt::fmt nlohmann_json::nlohmann_json CLI11::CLI11 PRIVATE yaml-cpp)
target_compile_definitions(cfw_cli_lib PRIVATE CFW_BENCH_CASES_DIR="${PROJECT_SOURCE_DIR}/bench/cases")

add_executable(cfw_cli main.cpp)
set_target_properties(cfw_cli PROPERTIES OUTPUT_NAME cfw)
target_link_libraries(cfw_cli PRIVATE cfw_cli_lib)
install(TARGETS cfw_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# cfw bench distributes its jobs over MPI ranks when built with it (bench/cluster.cpp).
# Only the C API is used: no C++ bindings library.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX QUIET)
option(CFW_WITH_MPI "cfw bench distributes its jobs over MPI ranks under mpirun (needs MPI, e.g. libopenmpi-dev)"
  ${MPI_CXX_FOUND})
if(CFW_WITH_MPI)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "CFW_WITH_MPI is ON but no MPI was found (Debian: apt-get install libopenmpi-dev openmpi-bin)")
  endif()
  target_link_libraries(cfw_cli_lib PRIVATE MPI::MPI_CXX)
  target_link_options(cfw_cli_lib INTERFACE -Wl,--as-needed)  # drops libmpi_cxx, which FindMPI lists anyway
  target_compile_definitions(cfw_cli_lib PRIVATE CFW_WITH_MPI)
  message(STATUS "cfw bench: MPI support on (${MPI_CXX_LIBRARIES})")
else()
  message(STATUS "cfw bench: MPI support off")
endif()
# The case sets and the robots and trajectories they name, in the source tree's layout under
# <prefix>/share/cfw, where an installed cfw bench finds its default set (bench/case_file.cpp, default_case_file()).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/bench/cases/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cfw/bench/cases)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/robots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cfw/data/robots)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/trajectories/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cfw/data/trajectories)
