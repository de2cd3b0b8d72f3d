radiopt_add_stage(reference DEPS radiopt_scene PRIVATE_DEPS radiopt_hierarchy embree nlohmann_json::nlohmann_json
  TEST_DEPS radiopt_solve)
