terrafit_add_test(io SOURCES test_csv.cpp LIBS terrafit::io)
