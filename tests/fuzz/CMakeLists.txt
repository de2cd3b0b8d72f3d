# libFuzzer targets for radiopt's five input readers (README "Hardening").
#
#   fuzz_gltf    ReadGltfScene (.gltf JSON and .glb)     seeds: testdata/fuzz/gltf/
#   fuzz_goals   ParseGoals against a fixed small scene  seeds: testdata/fuzz/goals/
#   fuzz_points  ParsePoints                             seeds: testdata/fuzz/points/
#   fuzz_photometry  ParseIes and ParseEulumdat          seeds: testdata/fuzz/photometry/
#   fuzz_grids   ParseGrids + LayOutGrids (fixed scene)  seeds: testdata/fuzz/grids/
#
# Configured only with -DRADIOPT_FUZZ=ON (clang), which also turns on
# ASan + UBSan for the whole tree: the fuzzers link the same instrumented
# libraries as the tests, so nothing is compiled twice. setup.sh's test mode
# runs each fuzzer for a bounded time; ctest replays the committed corpus
# (seeds and regressions) once through every fuzzer.

# Coverage feedback for libFuzzer from the reader sources themselves (and the
# JSON code they instantiate). Only these files: instrumenting every library
# would slow the sanitizer test run for no gain. The test binaries that link
# them get the coverage callbacks' no-op defaults from the sanitizer runtime.
set(_radiopt_fuzzed_sources
  "radiopt/scene/gltf_reader.cc"
  "radiopt/optimize/goals.cc"
  "radiopt/output/points_file.cc"
  "radiopt/photometry/ies_reader.cc"
  "radiopt/photometry/eulumdat_reader.cc"
  "radiopt/photometry/photometry_text.cc"
  "radiopt/photometry/photometric_table.cc"
  "radiopt/solve/grids_file.cc"
  "radiopt/solve/grids.cc")
foreach(src IN LISTS _radiopt_fuzzed_sources)
  get_filename_component(dir "${PROJECT_SOURCE_DIR}/${src}" DIRECTORY)
  set_source_files_properties("${PROJECT_SOURCE_DIR}/${src}" DIRECTORY "${dir}"
    PROPERTIES COMPILE_OPTIONS "-fsanitize=fuzzer-no-link")
endforeach()

set(_radiopt_fuzz_corpus "${PROJECT_SOURCE_DIR}/testdata/fuzz")
foreach(reader gltf goals points photometry grids)
  add_executable(fuzz_${reader} ${reader}_fuzzer.cc)
  target_link_libraries(fuzz_${reader} PRIVATE radiopt::radiopt)
  target_compile_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer -Wall -Wextra)
  target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
  if(RADIOPT_BUILD_TESTS)
    # Every seed and every past crash, once each (-runs=0 replays the
    # directories without mutating): a regression fails this test.
    set(dirs "${_radiopt_fuzz_corpus}/${reader}")
    if(EXISTS "${_radiopt_fuzz_corpus}/regressions/${reader}")
      list(APPEND dirs "${_radiopt_fuzz_corpus}/regressions/${reader}")
    endif()
    add_test(NAME fuzz_${reader}.corpus COMMAND fuzz_${reader} -runs=0 ${dirs})
    set_tests_properties(fuzz_${reader}.corpus PROPERTIES LABELS fuzz)
  endif()
endforeach()
