radiopt_add_stage(output DEPS radiopt_solve PRIVATE_DEPS nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF)
