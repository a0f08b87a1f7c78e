# Mismatch-diagnosis tests (fast: < 20 s together; the full concealed bench is a CLI command).
if(TARGET terrafit::diagnosis)
  terrafit_add_test(diagnosis SOURCES test_diagnosis.cpp LIBS terrafit::diagnosis terrafit::calibration terrafit::io)
  if(TARGET terrafit_cli AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.cpp)
    terrafit_add_test(diagnosis_cli SOURCES test_cli.cpp LIBS terrafit::io)
    target_compile_definitions(test_diagnosis_cli PRIVATE TERRAFIT_CLI="$<TARGET_FILE:terrafit_cli>")
    add_dependencies(test_diagnosis_cli terrafit_cli)
  endif()
endif()
