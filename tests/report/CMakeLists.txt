terrafit_add_test(report_svg SOURCES svg_test.cpp LIBS terrafit::report)
terrafit_add_test(report SOURCES metrics_test.cpp report_test.cpp LIBS terrafit::report)
