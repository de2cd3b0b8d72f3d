radiopt_add_stage(scene DEPS radiopt_base radiopt_photometry PRIVATE_DEPS TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json PkgConfig::STB
  TEST_DEPS PkgConfig::STB)
