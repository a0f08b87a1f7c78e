terrafit_add_module(io)
