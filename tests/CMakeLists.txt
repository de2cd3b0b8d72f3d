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
# that the check reports each kind of violation it knows.
add_test(NAME house_rules COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/house_rules/check_house_rules.sh
  ${PROJECT_SOURCE_DIR})
add_test(NAME house_rules_reports_violations
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/house_rules/expect_violations.sh)
