terrafit_add_test(geometry SOURCES test_foot.cpp LIBS terrafit::geometry)
