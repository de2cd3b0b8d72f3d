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
option(RADIOPT_SANITIZE "Instrument everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(RADIOPT_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang; implies RADIOPT_SANITIZE)" OFF)
# Unity builds compile each stage's library and test sources in batches of 8
# files (the Eigen, Ceres and JSON headers parsed once per batch): the test
# command's sanitizer tree builds about a third faster (README "Hardening";
# the Release tree was not timed apart). Off for
# trees one edits in, where a change would recompile its whole batch.
option(RADIOPT_UNITY_BUILD "Compile each stage's sources in unity batches" OFF)

# Sanitizers apply to every target, so the libraries, tools and tests all
# carry the checks (README "Hardening"). UB stops the program instead of
# printing and going on, so a test that triggers it fails. Optimisation and
# debug-info level come from the build type (setup.sh uses -O2 with line
# tables only: usable stack traces, and Eigen's small-vector code inlined).
if(RADIOPT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "radiopt: RADIOPT_FUZZ needs clang (libFuzzer), not "
      "${CMAKE_CXX_COMPILER_ID}; configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(RADIOPT_SANITIZE ON)
endif()
if(RADIOPT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    # Eigen exempt from UBSan only, so that its small functions still inline
    # (the file says why and what stays checked).
    add_compile_options(-fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/cmake/sanitizer_ignorelist.txt)
  endif()
  add_link_options(-fsanitize=address,undefined)
endif()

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
# cpp-httplib for the studio stage's HTTP server (Debian builds it as a library).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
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
add_subdirectory(radiopt/photometry)
add_subdirectory(radiopt/scene)
add_subdirectory(radiopt/hierarchy)
add_subdirectory(radiopt/solve)
add_subdirectory(radiopt/reference)
add_subdirectory(radiopt/perception)
add_subdirectory(radiopt/objective)
add_subdirectory(radiopt/optimize)
add_subdirectory(radiopt/output)
add_subdirectory(radiopt/batch)
add_subdirectory(radiopt/bench)
add_subdirectory(radiopt/studio)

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
if(RADIOPT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Installation as a CMake package: find_package(radiopt) + radiopt::radiopt.
#
#   cmake --install build/release --prefix /opt/radiopt
#
# installs include/radiopt/radiopt.h, include/radiopt/<stage>/*.h (from
# radiopt_add_stage), lib/libradiopt_<stage>.a and, under
# lib/cmake/radiopt/, radioptTargets.cmake, radioptConfig.cmake and
# radioptConfigVersion.cmake. Everything follows RADIOPT_STAGES, so a new
# stage is packaged by its radiopt_add_stage() call alone.
include(CMakePackageConfigHelpers)

# Consumers compile radiopt's headers, which need C++17 (std::optional,
# inline variables); carry that requirement instead of documenting it.
target_compile_features(radiopt INTERFACE cxx_std_17)

install(FILES radiopt/radiopt.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/radiopt)

# Private headers (<stage>/internal/) stay out of the package unless an
# installed header includes one, directly or through another radiopt header.
# The closure is computed when installing, not when configuring, so editing
# an #include needs no re-configure.
set(_radiopt_public_headers ${PROJECT_SOURCE_DIR}/radiopt/radiopt.h)
foreach(stage IN LISTS RADIOPT_STAGES)
  get_target_property(stage_dir ${stage} SOURCE_DIR)
  list(APPEND _radiopt_public_headers "${stage_dir}/*.h")
endforeach()
install(CODE "
  set(_radiopt_source_dir \"${PROJECT_SOURCE_DIR}\")
  set(_radiopt_include_dir \"${CMAKE_INSTALL_INCLUDEDIR}\")
  set(_radiopt_public_globs \"${_radiopt_public_headers}\")
")
install(CODE [[
  file(GLOB _radiopt_installed ${_radiopt_public_globs})
  set(_radiopt_queue ${_radiopt_installed})
  while(_radiopt_queue)
    list(POP_FRONT _radiopt_queue _radiopt_header)
    file(STRINGS "${_radiopt_header}" _radiopt_lines
      REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<]radiopt/[^\">]+[\">]")
    foreach(_radiopt_line IN LISTS _radiopt_lines)
      string(REGEX REPLACE "^[^\"<]*[\"<](radiopt/[^\">]+)[\">].*$" "\\1"
        _radiopt_rel "${_radiopt_line}")
      set(_radiopt_file "${_radiopt_source_dir}/${_radiopt_rel}")
      # list(FIND), not IN_LIST: install scripts run with no policies set.
      list(FIND _radiopt_installed "${_radiopt_file}" _radiopt_seen)
      if(NOT _radiopt_seen EQUAL -1)
        continue()
      endif()
      list(APPEND _radiopt_installed "${_radiopt_file}")
      if(NOT EXISTS "${_radiopt_file}")
        message(WARNING "radiopt: ${_radiopt_header} includes <${_radiopt_rel}>, "
          "which does not exist; the installed header will not compile")
        continue()
      endif()
      list(APPEND _radiopt_queue "${_radiopt_file}")
      get_filename_component(_radiopt_rel_dir "${_radiopt_rel}" DIRECTORY)
      file(INSTALL DESTINATION "${CMAKE_INSTALL_PREFIX}/${_radiopt_include_dir}/${_radiopt_rel_dir}"
        TYPE FILE FILES "${_radiopt_file}")
    endforeach()
  endwhile()
]])

install(TARGETS radiopt ${RADIOPT_STAGES}
  EXPORT radioptTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT radioptTargets NAMESPACE radiopt::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/radiopt)

# The packages radioptConfig.cmake must find: one for each imported target
# that a built stage links, PUBLIC or PRIVATE (a static library's private
# dependencies are in its exported link interface as $<LINK_ONLY:...>).
# Each entry is "<imported target>=<name the Config file tests for>". A stage
# that links an imported target not listed here stops the configure, since
# the installed package would otherwise fail only in a consumer's build.
set(_radiopt_dependency_map
  "Eigen3::Eigen=Eigen3"
  "Threads::Threads=Threads"
  "TinyGLTF::TinyGLTF=TinyGLTF"
  "nlohmann_json::nlohmann_json=nlohmann_json"
  "embree=embree"
  "Ceres::ceres=Ceres"
  "PkgConfig::STB=STB"
  "PkgConfig::HTTPLIB=HTTPLIB")
set(RADIOPT_CONFIG_DEPENDENCIES "")
foreach(stage IN LISTS RADIOPT_STAGES)
  get_target_property(direct ${stage} LINK_LIBRARIES)
  get_target_property(interface ${stage} INTERFACE_LINK_LIBRARIES)
  set(items "")
  foreach(item IN LISTS direct interface)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" item "${item}")
    list(APPEND items "${item}")
  endforeach()
  list(REMOVE_DUPLICATES items)
  foreach(item IN LISTS items)
    if(item IN_LIST RADIOPT_STAGES)
      continue()
    endif()
    if(NOT TARGET "${item}")
      if(item MATCHES "^radiopt_")
        # A stage skipped for having no sources yet: consumers would get
        # -l${item} and fail to link.
        message(WARNING "radiopt: stage ${stage} links ${item}, which is not a built "
          "stage; the installed package will not link until it has sources")
      endif()
      continue()  # A plain library name (m, dl).
    endif()
    get_target_property(imported ${item} IMPORTED)
    if(NOT imported)
      continue()  # A project target: install(EXPORT) itself checks those.
    endif()
    set(package "")
    foreach(entry IN LISTS _radiopt_dependency_map)
      if(entry MATCHES "^(.*)=(.*)$" AND CMAKE_MATCH_1 STREQUAL item)
        set(package ${CMAKE_MATCH_2})
      endif()
    endforeach()
    if(NOT package)
      message(FATAL_ERROR "radiopt: stage ${stage} links ${item}, which the installed "
        "package cannot re-create: add it to _radiopt_dependency_map in CMakeLists.txt "
        "and a find_dependency() for it to cmake/radioptConfig.cmake.in")
    endif()
    list(APPEND RADIOPT_CONFIG_DEPENDENCIES ${package})
  endforeach()
endforeach()
list(REMOVE_DUPLICATES RADIOPT_CONFIG_DEPENDENCIES)
message(STATUS "radiopt: installed package depends on ${RADIOPT_CONFIG_DEPENDENCIES}")

configure_package_config_file(cmake/radioptConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/radioptConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/radiopt)
# 0.x: a minor release may break the API, so only the same 0.MINOR matches.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/radioptConfigVersion.cmake
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/radioptConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/radioptConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/radiopt)
