terrafit_add_module(diagnosis DEPENDS terrafit::calibration terrafit::dem terrafit::report)
