terrafit_add_test(report_svg SOURCES svg_test.cpp LIBS terrafit::report)
