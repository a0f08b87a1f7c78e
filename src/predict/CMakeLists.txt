terrafit_add_module(predict DEPENDS terrafit::calibration)
