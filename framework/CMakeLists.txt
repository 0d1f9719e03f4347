# The robot shipped in data/ is also the built-in default: embed its text.
set(CFW_DEFAULT_ROBOT ${PROJECT_SOURCE_DIR}/data/robots/puma560.yaml)
file(READ ${CFW_DEFAULT_ROBOT} CFW_DEFAULT_ROBOT_TEXT)
configure_file(src/default_robot.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_robot.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CFW_DEFAULT_ROBOT})

add_library(cfw SHARED
  src/error.cpp
  src/io.cpp
  src/options.cpp
  src/robot.cpp
  src/robot_file.cpp
  src/urdf.cpp
  src/mjcf.cpp
  src/yaml.cpp
  src/trajectory.cpp
  src/task_set.cpp
  src/dynamics.cpp
  src/regressor.cpp
  src/reactions.cpp
  src/composed_objective.cpp
  src/memory.cpp
  src/geometry.cpp
  src/urdf_geometry.cpp
  src/interfaces.cpp
  src/boundary.cpp
  src/problem.cpp
  src/optimization.cpp
  src/start_point.cpp
  src/direct.cpp
  src/certificate.cpp
  src/least_squares.cpp
  src/summary.cpp
  src/registry.cpp
  src/conformance.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_robot.cpp)
add_library(cfw::framework ALIAS cfw)
target_include_directories(cfw PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cfw PUBLIC Eigen3::Eigen PRIVATE fmt::fmt yaml-cpp Boost::boost
  PkgConfig::URDFDOM PkgConfig::TINYXML PkgConfig::ASSIMP $<BUILD_INTERFACE:cfw_mujoco> $<BUILD_INTERFACE:cfw_cholmod> OpenSSL::Crypto ${CMAKE_DL_LIBS})
target_compile_definitions(cfw PRIVATE BOOST_DLL_USE_STD_FS)
set_target_properties(cfw PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
# Install rules and the CMake package (find_package(cfw)): cmake/CfwPackage.cmake.
include(${PROJECT_SOURCE_DIR}/cmake/CfwPackage.cmake)
