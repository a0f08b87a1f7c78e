# Robustness (docs/robustness.md): all-or-nothing outputs, DEM run limits, and the CLI run as a user runs it.
terrafit_add_test(output_set SOURCES test_output_set.cpp LIBS terrafit::io TIMEOUT 60)
terrafit_add_test(run_limits SOURCES test_run_limits.cpp LIBS terrafit::dem TIMEOUT 60)
if(TARGET terrafit_cli)
  terrafit_add_test(robustness_cli SOURCES test_cli.cpp LIBS terrafit::io TIMEOUT 120)
  target_compile_definitions(test_robustness_cli PRIVATE TERRAFIT_CLI="$<TARGET_FILE:terrafit_cli>")
  add_dependencies(test_robustness_cli terrafit_cli)
  # The foot options every command that takes a foot shares (docs/cli.md, "The foot").
  terrafit_add_test(foot_cli SOURCES test_foot_options.cpp LIBS terrafit::calibration terrafit::geometry terrafit::io
                    TIMEOUT 300)
  target_compile_definitions(test_foot_cli PRIVATE TERRAFIT_CLI="$<TARGET_FILE:terrafit_cli>")
  add_dependencies(test_foot_cli terrafit_cli)
  terrafit_add_test(bulk_test_cli SOURCES test_bulk_cli.cpp LIBS terrafit::io TIMEOUT 60)
  target_compile_definitions(test_bulk_test_cli PRIVATE TERRAFIT_CLI="$<TARGET_FILE:terrafit_cli>")
  add_dependencies(test_bulk_test_cli terrafit_cli)
  # The calibrated sand presets' names in every command that takes a sand (dem::calibrated_sand_presets()).
  terrafit_add_test(presets_cli SOURCES test_presets_cli.cpp LIBS terrafit::dem terrafit::io TIMEOUT 60)
  target_compile_definitions(test_presets_cli PRIVATE TERRAFIT_CLI="$<TARGET_FILE:terrafit_cli>")
  add_dependencies(test_presets_cli terrafit_cli)
endif()
