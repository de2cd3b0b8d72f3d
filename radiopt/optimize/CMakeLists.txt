radiopt_add_stage(optimize DEPS radiopt_objective Ceres::ceres)
