# cfw_check_plugins: runs the SDK's conformance checks (cfw/conformance.hpp) on plugins by name.
#   cfw_check_plugins --plugin-path <dir> objective/peak_moment model/scaled_links -o min_scale=0.2
cmake_minimum_required(VERSION 3.20)
project(cfw_check_plugins LANGUAGES CXX)
find_package(cfw 0.1 REQUIRED)
add_executable(cfw_check_plugins check_plugins.cpp)
target_link_libraries(cfw_check_plugins PRIVATE cfw::conformance)
# Installed, it keeps the path to the libcfw it was linked with.
set_target_properties(cfw_check_plugins PROPERTIES INSTALL_RPATH_USE_LINK_PATH ON)
install(TARGETS cfw_check_plugins RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
