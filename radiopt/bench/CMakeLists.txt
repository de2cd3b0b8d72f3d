radiopt_add_stage(bench DEPS radiopt_optimize radiopt_output radiopt_reference nlohmann_json::nlohmann_json)

# The harness's data: speed/accuracy targets and gnuplot scripts, found by
# radiopt_bench through --bench_dir (default: the source tree's bench/).
install(FILES ${PROJECT_SOURCE_DIR}/bench/targets.json
  DESTINATION ${CMAKE_INSTALL_DATADIR}/radiopt/bench)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/bench/plots
  DESTINATION ${CMAKE_INSTALL_DATADIR}/radiopt/bench FILES_MATCHING PATTERN "*.gp")
if(TARGET bench_test)
  target_compile_definitions(bench_test PRIVATE RADIOPT_BENCH_DIR="${PROJECT_SOURCE_DIR}/bench")
endif()
