terrafit_add_test(predict SOURCES test_predictor.cpp test_from_fit.cpp LIBS terrafit::predict TIMEOUT 120)
