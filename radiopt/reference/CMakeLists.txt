radiopt_add_stage(reference DEPS radiopt_scene PRIVATE_DEPS embree nlohmann_json::nlohmann_json)
