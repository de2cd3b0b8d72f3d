# Cross-stage and tool tests. Unit tests live beside the code in radiopt/.
file(GLOB tool_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
if(tool_test_sources)
  add_executable(tools_test ${tool_test_sources})
  target_link_libraries(tools_test PRIVATE radiopt::radiopt nlohmann_json::nlohmann_json
    GTest::gtest GTest::gtest_main)
  target_include_directories(tools_test PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(tools_test PRIVATE
    RADIOPT_TESTDATA_DIR="${PROJECT_SOURCE_DIR}/testdata"
    RADIOPT_TOOLS_DIR="$<TARGET_FILE_DIR:tool_radiopt_scene_info>")
  add_dependencies(tools_test ${RADIOPT_TOOL_TARGETS})
  gtest_discover_tests(tools_test DISCOVERY_TIMEOUT 60)
endif()

# House rules (layering, no references outside the repository), and proof
# that the check reports each kind of violation it knows. They read the
# sources, not the binaries, so the sanitizer tree does not repeat them.
if(NOT RADIOPT_SANITIZE)
  add_test(NAME house_rules COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/house_rules/check_house_rules.sh
    ${PROJECT_SOURCE_DIR})
  add_test(NAME house_rules_reports_violations
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/house_rules/expect_violations.sh)
  # Formatting (clang-format 14 against .clang-format) over the files of
  # house_rules/format_scope.txt, and proof that it reports a planted file.
  add_test(NAME house_rules_format
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/house_rules/check_format.sh --root ${PROJECT_SOURCE_DIR})
  add_test(NAME house_rules_format_reports_violations
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/house_rules/expect_format_violations.sh)
endif()

# The studio in headless Chromium (web/test/studio_browser_test.mjs): exit 77
# = skipped where Chromium or web/node_modules is missing, never under CI.
# Not in the sanitizer tree, where the optimiser is too slow for its budget.
find_program(RADIOPT_NODE node)
if(RADIOPT_NODE AND NOT RADIOPT_SANITIZE)
  add_test(NAME studio_browser COMMAND ${RADIOPT_NODE}
    ${PROJECT_SOURCE_DIR}/web/test/studio_browser_test.mjs $<TARGET_FILE:tool_radiopt_studio>
    ${CMAKE_BINARY_DIR}/studio_browser)
  set_tests_properties(studio_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180 RUN_SERIAL TRUE)
endif()
# A real single-node Slurm cluster runs a batch (radiopt_batch slurm), with a
# task cancelled and the batch resumed; skipped (77) only outside CI where the
# daemons cannot run.
add_test(NAME slurm_cluster COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_cluster_test.sh
  $<TARGET_FILE_DIR:tool_radiopt_batch> ${PROJECT_SOURCE_DIR}/testdata)
# Started first (COST): it mostly waits on Slurm's scheduler, so it overlaps the
# CPU-bound tests instead of running nearly alone at the end of a fresh run.
set_tests_properties(slurm_cluster PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 COST 1000)
# The Kubernetes Indexed Job radiopt_batch k8s writes: parsed with PyYAML and
# round-tripped through the Kubernetes API's Python models (Debian's
# python3-yaml, python3-kubernetes; no cluster).
add_test(NAME batch_k8s_job COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/k8s/k8s_job_test.py
  $<TARGET_FILE_DIR:tool_radiopt_batch> ${PROJECT_SOURCE_DIR}/testdata)
