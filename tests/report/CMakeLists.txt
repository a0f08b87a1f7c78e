terrafit_add_test(report_svg SOURCES svg_test.cpp LIBS terrafit::report)
terrafit_add_test(report SOURCES metrics_test.cpp report_test.cpp LIBS terrafit::report)
# End-to-end through the CLI and headless Chromium (skips itself when either is missing). zlib decodes the
# screenshot PNG (Debian zlib1g-dev).
find_package(ZLIB REQUIRED)
terrafit_add_test(report_browser SOURCES browser_test.cpp LIBS nlohmann_json::nlohmann_json ZLIB::ZLIB TIMEOUT 300
                  LABELS browser)
if(TARGET terrafit_cli)
  add_dependencies(test_report_browser terrafit_cli)
endif()
