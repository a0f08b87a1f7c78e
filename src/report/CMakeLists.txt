terrafit_add_module(report DEPENDS terrafit::calibration)
