# radiopt: goal-based lighting design by optimisation on hierarchical radiosity.
cmake_minimum_required(VERSION 3.22)
project(radiopt VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(RADIOPT_BUILD_TESTS "Build the unit and tool tests" ON)
option(RADIOPT_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)
option(RADIOPT_BUILD_TOOLS "Build the command-line tools" ON)

include(GNUInstallDirs)

# Dependencies: all Debian 12 packages (see third_party_notes/).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(embree 3 REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
if(RADIOPT_BUILD_TOOLS OR RADIOPT_BUILD_TESTS)
  find_package(gflags REQUIRED)
  find_package(glog REQUIRED)
endif()
if(RADIOPT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
endif()
if(RADIOPT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

include(cmake/RadioptStage.cmake)

# Pipeline stages, in dependency order (a stage uses only base/ and the
# stages listed before it).
add_subdirectory(radiopt/base)
add_subdirectory(radiopt/scene)
add_subdirectory(radiopt/hierarchy)
add_subdirectory(radiopt/solve)
add_subdirectory(radiopt/perception)
add_subdirectory(radiopt/objective)
add_subdirectory(radiopt/optimize)
add_subdirectory(radiopt/output)

# The umbrella target that users link: radiopt::radiopt.
add_library(radiopt INTERFACE)
add_library(radiopt::radiopt ALIAS radiopt)
target_link_libraries(radiopt INTERFACE ${RADIOPT_STAGES})
target_include_directories(radiopt INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

if(RADIOPT_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(RADIOPT_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# Installation as a CMake package: find_package(radiopt) + radiopt::radiopt.
include(CMakePackageConfigHelpers)
install(FILES radiopt/radiopt.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/radiopt)
install(TARGETS radiopt ${RADIOPT_STAGES}
  EXPORT radioptTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT radioptTargets NAMESPACE radiopt::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/radiopt)
configure_package_config_file(cmake/radioptConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/radioptConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/radiopt)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/radioptConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/radioptConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/radioptConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/radiopt)
