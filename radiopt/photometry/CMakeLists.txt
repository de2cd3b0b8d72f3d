radiopt_add_stage(photometry DEPS radiopt_base)
