terrafit_add_test(io SOURCES test_csv.cpp test_reading.cpp test_number_format.cpp test_json_fields.cpp LIBS terrafit::io)
# The reading flags on the CLI: runs the built binary.
if(TARGET terrafit_cli)
  terrafit_add_test(io_cli SOURCES test_read_flags_cli.cpp LIBS terrafit::io)
  target_compile_definitions(test_io_cli PRIVATE TERRAFIT_CLI="$<TARGET_FILE:terrafit_cli>")
  add_dependencies(test_io_cli terrafit_cli)
endif()
