radiopt_add_stage(optimize DEPS radiopt_objective radiopt_reference Ceres::ceres PRIVATE_DEPS nlohmann_json::nlohmann_json)
