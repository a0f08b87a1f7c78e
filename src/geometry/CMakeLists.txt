terrafit_add_module(geometry DEPENDS terrafit::io)
