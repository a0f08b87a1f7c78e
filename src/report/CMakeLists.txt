terrafit_add_module(report DEPENDS terrafit::calibration)
# Where `terrafit report` finds the bundled curves when given no input (override with --data DIR).
target_compile_definitions(terrafit_report PRIVATE TERRAFIT_DATA_DIR="${PROJECT_SOURCE_DIR}/test_data/han2020")
