# The robot shipped in data/ is also the built-in default: embed its text.
set(CFW_DEFAULT_ROBOT ${PROJECT_SOURCE_DIR}/data/robots/puma560.yaml)
file(READ ${CFW_DEFAULT_ROBOT} CFW_DEFAULT_ROBOT_TEXT)
configure_file(src/robot/default_robot.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_robot.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CFW_DEFAULT_ROBOT})

add_library(cfw SHARED
  src/core/error.cpp
  src/core/io.cpp
  src/core/options.cpp
  src/robot/robot.cpp
  src/robot/robot_file.cpp
  src/robot/urdf.cpp
  src/robot/mjcf.cpp
  src/yaml/yaml.cpp
  src/motion/trajectory.cpp
  src/motion/task_set.cpp
  src/dynamics/dynamics.cpp
  src/dynamics/regressor.cpp
  src/problem/reactions.cpp
  src/problem/composed_objective.cpp
  src/core/memory.cpp
  src/robot/geometry.cpp
  src/robot/urdf_geometry.cpp
  src/problem/interfaces.cpp
  src/problem/boundary.cpp
  src/problem/problem.cpp
  src/optimization/optimization.cpp
  src/optimization/start_point.cpp
  src/optimization/direct.cpp
  src/certificate/certificate.cpp
  src/core/least_squares.cpp
  src/problem/summary.cpp
  src/plugin_host/registry.cpp
  src/conformance/conformance.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_robot.cpp)
add_library(cfw::framework ALIAS cfw)
target_include_directories(cfw PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cfw PUBLIC Eigen3::Eigen PRIVATE fmt::fmt yaml-cpp Boost::boost
  PkgConfig::URDFDOM PkgConfig::TINYXML PkgConfig::ASSIMP $<BUILD_INTERFACE:cfw_mujoco> $<BUILD_INTERFACE:cfw_cholmod> OpenSSL::Crypto ${CMAKE_DL_LIBS})
target_compile_definitions(cfw PRIVATE BOOST_DLL_USE_STD_FS)
target_include_directories(cfw PRIVATE src/core)
set_target_properties(cfw PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
# Install rules and the CMake package (find_package(cfw)): cmake/CfwPackage.cmake.
include(${PROJECT_SOURCE_DIR}/cmake/CfwPackage.cmake)
