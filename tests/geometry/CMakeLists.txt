terrafit_add_test(geometry SOURCES test_foot.cpp test_foot_json.cpp LIBS terrafit::geometry)
