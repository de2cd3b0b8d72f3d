radiopt_add_stage(base DEPS Eigen3::Eigen Threads::Threads nlohmann_json::nlohmann_json)
