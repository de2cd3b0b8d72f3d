radiopt_add_stage(output DEPS radiopt_solve radiopt_optimize
  PRIVATE_DEPS radiopt_perception nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF PkgConfig::STB
  TEST_DEPS TinyGLTF::TinyGLTF PkgConfig::STB)
