terrafit_add_test(study SOURCES test_study.cpp LIBS terrafit::study TIMEOUT 300)
