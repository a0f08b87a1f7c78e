# Calibration engine tests: fast (< 30 s together). The pavlov validation skips when ../shared is absent.
file(GLOB TERRAFIT_CAL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(FILTER TERRAFIT_CAL_TESTS EXCLUDE REGEX "test_cli\\.cpp$")
terrafit_add_test(calibration SOURCES ${TERRAFIT_CAL_TESTS} LIBS terrafit::calibration terrafit::io GSL::gsl)
# CLI tests run the built binary and check exit codes 0 / 1 / 2 and the output.
if(TARGET terrafit_cli AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.cpp)
  terrafit_add_test(calibration_cli SOURCES test_cli.cpp LIBS terrafit::calibration terrafit::io)
  target_compile_definitions(test_calibration_cli PRIVATE TERRAFIT_CLI="$<TARGET_FILE:terrafit_cli>")
  add_dependencies(test_calibration_cli terrafit_cli)
endif()
