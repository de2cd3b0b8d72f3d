radiopt_add_stage(hierarchy DEPS radiopt_scene PRIVATE_DEPS embree)
