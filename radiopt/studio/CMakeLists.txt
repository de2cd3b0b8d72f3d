radiopt_add_stage(studio DEPS radiopt_output radiopt_optimize nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS PkgConfig::HTTPLIB
  TEST_DEPS PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)
