# The robot shipped in data/ is also the built-in default: embed its text.
set(CFW_DEFAULT_ROBOT ${PROJECT_SOURCE_DIR}/data/robots/puma560.yaml)
file(READ ${CFW_DEFAULT_ROBOT} CFW_DEFAULT_ROBOT_TEXT)
configure_file(src/robot/default_robot.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_robot.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CFW_DEFAULT_ROBOT})

# The kernel in layers (docs/development.md, "Layers"), lowest first. Each layer is an object
# library that sees only its own and lower layers' headers: the public ones it owns (include/cfw,
# linked into build/framework/layers/<layer>/cfw) and the private ones in src/<layer>. A lower
# layer therefore cannot include, nor call, a higher one. libcfw is all of them in one shared
# library, the only one plugins link; its users see every public header as before.
set(cfw_layers_dir ${CMAKE_CURRENT_BINARY_DIR}/layers)
file(REMOVE_RECURSE ${cfw_layers_dir})
set(cfw_layer_headers "")
set(cfw_layers "")
# cfw_layer(<name> HEADERS <include/cfw headers> SOURCES <files> [USES <lower layers and targets>])
function(cfw_layer name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "HEADERS;SOURCES;USES")
  if(arg_UNPARSED_ARGUMENTS OR NOT arg_SOURCES)
    message(FATAL_ERROR "cfw_layer(${name}): unknown arguments '${arg_UNPARSED_ARGUMENTS}' or no SOURCES")
  endif()
  add_library(cfw_${name} OBJECT ${arg_SOURCES})
  file(MAKE_DIRECTORY ${cfw_layers_dir}/${name}/cfw)
  foreach(header IN LISTS arg_HEADERS)
    if(header IN_LIST cfw_layer_headers)
      message(FATAL_ERROR "cfw_layer(${name}): cfw/${header} already belongs to another layer")
    endif()
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/include/cfw/${header} ${cfw_layers_dir}/${name}/cfw/${header}
         SYMBOLIC)
  endforeach()
  target_include_directories(cfw_${name} PUBLIC ${cfw_layers_dir}/${name} ${CMAKE_CURRENT_SOURCE_DIR}/src/${name})
  target_link_libraries(cfw_${name} PUBLIC ${arg_USES})
  set(cfw_layer_headers ${cfw_layer_headers} ${arg_HEADERS} PARENT_SCOPE)
  set(cfw_layers ${cfw_layers} cfw_${name} PARENT_SCOPE)
endfunction()

# Errors, numeric types, plugin options, files (read, written all or nothing), least squares,
# the memory limit.
cfw_layer(core
  HEADERS error.hpp types.hpp options.hpp io.hpp least_squares.hpp
  SOURCES src/core/error.cpp src/core/io.cpp src/core/options.cpp src/core/least_squares.cpp src/core/memory.cpp
  USES Eigen3::Eigen fmt::fmt)
# The checked YAML field readers every input format uses.
cfw_layer(yaml HEADERS yaml.hpp SOURCES src/yaml/yaml.cpp USES cfw_core yaml-cpp)
# The robot: chain, links, the native, URDF and MJCF files, link geometry.
cfw_layer(robot
  HEADERS placement.hpp geometry.hpp robot.hpp urdf.hpp mjcf.hpp
  SOURCES src/robot/robot.cpp src/robot/robot_file.cpp src/robot/urdf.cpp src/robot/urdf_geometry.cpp
          src/robot/mjcf.cpp src/robot/geometry.cpp ${CMAKE_CURRENT_BINARY_DIR}/default_robot.cpp
  USES cfw_yaml PkgConfig::URDFDOM PkgConfig::TINYXML PkgConfig::ASSIMP cfw_mujoco)
# Joint motion: trajectories and task sets.
cfw_layer(motion
  HEADERS trajectory.hpp spline.hpp
  SOURCES src/motion/trajectory.cpp src/motion/spline.cpp src/motion/trajectory_csv.cpp src/motion/trajectory_yaml.cpp
          src/motion/task_set.cpp
  USES cfw_robot)
# Newton-Euler and the reaction regressor (src/dynamics/regressor.hpp: private).
cfw_layer(dynamics
  HEADERS dynamics.hpp newton_euler.hpp reaction_history.hpp
  SOURCES src/dynamics/newton_euler.cpp src/dynamics/regressor.cpp src/dynamics/reaction_history.cpp
  USES cfw_motion)
# The plugin interfaces (model, objective, solver), the reactions objectives see, the Problem
# value type that assembles and checks them, and the boundary every plugin call crosses.
cfw_layer(problem
  HEADERS model.hpp objective.hpp reactions.hpp solver.hpp problem.hpp plugin.hpp boundary.hpp
  SOURCES src/problem/interfaces.cpp src/problem/summary.cpp src/problem/reactions.cpp src/problem/reduction.cpp
          src/problem/composed_objective.cpp src/problem/problem.cpp src/problem/boundary.cpp
          src/problem/plugin_files.cpp
  USES cfw_dynamics)
# Dual certificates of global optimality.
cfw_layer(certificate HEADERS certificate.hpp SOURCES src/certificate/certificate.cpp
  USES cfw_problem cfw_cholmod)
# Finding, loading (Boost.DLL, only here) and checking plugins.
cfw_layer(plugin_host HEADERS registry.hpp registry_objectives.hpp
  SOURCES src/plugin_host/registry.cpp src/plugin_host/registry_objectives.cpp
  USES cfw_problem Boost::boost OpenSSL::Crypto)
target_compile_definitions(cfw_plugin_host PRIVATE BOOST_DLL_USE_STD_FS)
# One optimization run: set-up, start point, solve, judgement, certificate, direct evaluation.
cfw_layer(optimization
  HEADERS optimization.hpp
  SOURCES src/optimization/optimization.cpp src/optimization/start_point.cpp src/optimization/direct.cpp
  USES cfw_certificate cfw_plugin_host)

# Every public header belongs to exactly one layer (conformance.hpp to libcfw_conformance, below).
file(GLOB cfw_public_headers CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/include/cfw
     ${CMAKE_CURRENT_SOURCE_DIR}/include/cfw/*.hpp)
foreach(header IN LISTS cfw_public_headers)
  if(NOT header IN_LIST cfw_layer_headers AND NOT header STREQUAL "conformance.hpp")
    message(FATAL_ERROR "framework/include/cfw/${header} belongs to no layer: name it in one cfw_layer() of framework/CMakeLists.txt")
  endif()
endforeach()

add_library(cfw SHARED)
add_library(cfw::framework ALIAS cfw)
target_link_libraries(cfw PRIVATE ${cfw_layers})
target_include_directories(cfw PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cfw PUBLIC Eigen3::Eigen PRIVATE fmt::fmt yaml-cpp Boost::boost
  PkgConfig::URDFDOM PkgConfig::TINYXML PkgConfig::ASSIMP $<BUILD_INTERFACE:cfw_mujoco> $<BUILD_INTERFACE:cfw_cholmod> OpenSSL::Crypto ${CMAKE_DL_LIBS})
set_target_properties(cfw PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

# In-tree tools only (tests, bench): libcfw and the kernel's private headers (src/<layer>: the
# regressor, the reduction, the design space), never installed. libcfw exports their symbols, but
# no installed header declares them, so they are not part of the plugin ABI (docs/sdk.md, "ABI").
add_library(cfw_internal INTERFACE)
add_library(cfw::internal ALIAS cfw_internal)
foreach(layer IN LISTS cfw_layers)
  string(REGEX REPLACE "^cfw_" "" layer ${layer})
  target_include_directories(cfw_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src/${layer})
endforeach()
target_link_libraries(cfw_internal INTERFACE cfw)

# Not in the runtime: the conformance checks (cfw/conformance.hpp), a test tool for plugin authors,
# in their own library above libcfw (tests, examples/check_plugins and the SDK link it).
add_library(cfw_conformance SHARED src/conformance/conformance.cpp)
add_library(cfw::conformance ALIAS cfw_conformance)
target_link_libraries(cfw_conformance PUBLIC cfw PRIVATE fmt::fmt)
# It composes objectives as the kernel does (the private composed_objective.hpp).
target_include_directories(cfw_conformance PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/problem)
set_target_properties(cfw_conformance PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
# Install rules and the CMake package (find_package(cfw)): cmake/CfwPackage.cmake.
include(${PROJECT_SOURCE_DIR}/cmake/CfwPackage.cmake)
