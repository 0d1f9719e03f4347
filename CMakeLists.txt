cmake_minimum_required(VERSION 3.20)
project(cfw VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CFW_BUILD_TESTS "Build the doctest suite" ON)
option(CFW_BUILD_BENCH "Build the benchmark program" ON)
option(CFW_SANITIZE "Build everything (libcfw, plugins, cli, tests) with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(CFW_CCACHE "Compile through ccache when it is installed" ON)
find_program(CFW_CCACHE_PROGRAM ccache)
if(CFW_CCACHE AND CFW_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  # Paths relative to the source tree, so that every clone (a CI checkout included) shares one cache.
  set(cfw_ccache ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=true ${CFW_CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${cfw_ccache})
  set(CMAKE_C_COMPILER_LAUNCHER ${cfw_ccache})
endif()

include(GNUInstallDirs)
# Build tree mirrors the install tree: bin/cfw, lib/libcfw.so, lib/cfw/plugins/*.so
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_BINDIR})
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR})
set(CFW_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cfw/plugins)
set(CFW_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cfw/plugins)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
# The build tree links with the install RUNPATH ($ORIGIN-relative, valid in both trees), plus the
# absolute directories of dependencies outside the system's (e.g. Open MPI). Otherwise CMake pads
# the build RUNPATH with ':' to the install RUNPATH's length, and each empty entry makes the loader
# search the current directory (scripts/check_runpath.sh).
set(CMAKE_BUILD_WITH_INSTALL_RPATH ON)
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
# URDF import: urdfdom parses, TinyXML (urdfdom's own XML library) gives line numbers and writes back.
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)  # mesh files of link geometry (STL, OBJ, DAE)
# MJCF import: MuJoCo's own compiler (Debian libmujoco-dev; its CMake package names a missing
# libqhull_r include directory, so the header and library are found directly).
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
add_library(cfw_mujoco INTERFACE)
target_include_directories(cfw_mujoco INTERFACE ${MUJOCO_INCLUDE_DIR})
target_link_libraries(cfw_mujoco INTERFACE ${MUJOCO_LIBRARY})
# SuiteSparse (Debian ships no CMake or pkg-config files for it): CHOLMOD for the certificate.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
add_library(cfw_cholmod INTERFACE)
target_include_directories(cfw_cholmod INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(cfw_cholmod INTERFACE ${CHOLMOD_LIBRARY})
find_package(CLI11 REQUIRED)
# libcrypto: the SHA-256 of each plugin file loaded (registry.cpp).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)

include(cmake/CfwPlugin.cmake)

add_compile_options(-Wall -Wextra)
# The libFuzzer targets (fuzz/, scripts/fuzz.sh; clang): everything built with ASan, UBSan and coverage.
option(CFW_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(CFW_BUILD_FUZZERS)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  set(CFW_PLUGIN_ALLOW_UNDEFINED ON)  # cmake/CfwPlugin.cmake: sanitizer runtimes may resolve only at load
endif()
if(CFW_SANITIZE)
  # Any UB report aborts (no recovery), so a test that triggers one fails; scripts/sanitize.sh.
  set(cfw_sanitize_flags -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_compile_options(${cfw_sanitize_flags})
  add_link_options(${cfw_sanitize_flags})
  set(CFW_PLUGIN_ALLOW_UNDEFINED ON)  # cmake/CfwPlugin.cmake: sanitizer runtimes may resolve only at load
endif()

add_subdirectory(framework)
add_subdirectory(plugins)
add_subdirectory(apps/cfw)
if(CFW_BUILD_TESTS)
  enable_testing()
  find_package(doctest REQUIRED)
  add_subdirectory(tests)
endif()
if(CFW_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(CFW_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
