radiopt_add_stage(solve DEPS radiopt_hierarchy)
