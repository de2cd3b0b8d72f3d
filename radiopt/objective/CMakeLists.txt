radiopt_add_stage(objective DEPS radiopt_solve radiopt_perception Ceres::ceres)
