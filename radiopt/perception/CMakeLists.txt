radiopt_add_stage(perception DEPS radiopt_base)
