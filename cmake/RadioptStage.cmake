# radiopt_add_stage(NAME DEPS <targets...>)
#
# Declares the library of one pipeline stage from the files in its folder:
# every *.cc except *_test.cc and *_benchmark.cc is a library source, all
# *_test.cc files form one test binary <name>_test, and every *_benchmark.cc
# becomes its own benchmark binary. Headers install under radiopt/<name>/.
set(RADIOPT_STAGES "" CACHE INTERNAL "")
function(radiopt_add_stage name)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS;TEST_DEPS" ${ARGN})
  file(GLOB all_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
  set(lib_sources "")
  set(test_sources "")
  set(bench_sources "")
  foreach(src IN LISTS all_sources)
    if(src MATCHES "_test\\.cc$")
      list(APPEND test_sources ${src})
    elseif(src MATCHES "_benchmark\\.cc$")
      list(APPEND bench_sources ${src})
    else()
      list(APPEND lib_sources ${src})
    endif()
  endforeach()
  if(NOT lib_sources)
    message(STATUS "radiopt: stage ${name} has no sources yet; skipped")
    return()
  endif()
  set(target radiopt_${name})
  add_library(${target} ${lib_sources})
  add_library(radiopt::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  # File-local names must then be unique within the stage (per target).
  set_target_properties(${target} PROPERTIES UNITY_BUILD ${RADIOPT_UNITY_BUILD})
  set(RADIOPT_STAGES ${RADIOPT_STAGES} ${target} CACHE INTERNAL "")

  file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
  install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/radiopt/${name})

  if(RADIOPT_BUILD_TESTS AND test_sources)
    add_executable(${name}_test ${test_sources})
    target_link_libraries(${name}_test PRIVATE ${target} ${ARG_TEST_DEPS}
      GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name}_test PRIVATE
      RADIOPT_TESTDATA_DIR="${PROJECT_SOURCE_DIR}/testdata")
    set_target_properties(${name}_test PROPERTIES UNITY_BUILD ${RADIOPT_UNITY_BUILD})
    gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 60)
  endif()
  if(RADIOPT_BUILD_BENCHMARKS)
    foreach(src IN LISTS bench_sources)
      get_filename_component(bench ${src} NAME_WE)
      add_executable(${bench} ${src})
      target_link_libraries(${bench} PRIVATE ${target} benchmark::benchmark benchmark::benchmark_main)
      target_compile_definitions(${bench} PRIVATE
        RADIOPT_TESTDATA_DIR="${PROJECT_SOURCE_DIR}/testdata")
    endforeach()
  endif()
endfunction()
