terrafit_add_module(models DEPENDS terrafit::geometry terrafit::io)
