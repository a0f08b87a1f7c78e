terrafit_add_test(study SOURCES test_study.cpp test_calibrate.cpp LIBS terrafit::study TIMEOUT 300)
