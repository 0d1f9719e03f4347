add_executable(cfw_cli main.cpp report.cpp plot.cpp outputs.cpp density_output.cpp)
set_target_properties(cfw_cli PROPERTIES OUTPUT_NAME cfw)
target_link_libraries(cfw_cli PRIVATE cfw::framework fmt::fmt nlohmann_json::nlohmann_json CLI11::CLI11)
install(TARGETS cfw_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# cfw bench (bench.cpp): case files and the default case set, and MPI over ranks when built with it.
target_sources(cfw_cli PRIVATE bench.cpp)
target_link_libraries(cfw_cli PRIVATE yaml-cpp)
target_compile_definitions(cfw_cli PRIVATE CFW_BENCH_CASES_DIR="${PROJECT_SOURCE_DIR}/bench/cases")
# Only the C API is used: no C++ bindings library.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX QUIET)
option(CFW_WITH_MPI "cfw bench distributes its jobs over MPI ranks under mpirun (needs MPI, e.g. libopenmpi-dev)"
  ${MPI_CXX_FOUND})
if(CFW_WITH_MPI)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "CFW_WITH_MPI is ON but no MPI was found (Debian: apt-get install libopenmpi-dev openmpi-bin)")
  endif()
  target_link_libraries(cfw_cli PRIVATE MPI::MPI_CXX)
  target_link_options(cfw_cli PRIVATE -Wl,--as-needed)  # drops libmpi_cxx, which FindMPI lists anyway
  target_compile_definitions(cfw_cli PRIVATE CFW_WITH_MPI)
  message(STATUS "cfw bench: MPI support on (${MPI_CXX_LIBRARIES})")
else()
  message(STATUS "cfw bench: MPI support off")
endif()
# The case sets and the robots and trajectories they name, in the source tree's layout under
# <prefix>/share/cfw, where an installed cfw bench finds its default set (bench.cpp, default_case_file()).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/bench/cases/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cfw/bench/cases)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/robots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cfw/data/robots)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/trajectories/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cfw/data/trajectories)
