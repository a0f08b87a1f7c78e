terrafit_add_module(models DEPENDS terrafit::io)
