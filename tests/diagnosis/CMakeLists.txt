# Mismatch-diagnosis tests (fast: < 20 s together; the full concealed bench is a CLI command).
if(TARGET terrafit::diagnosis)
  terrafit_add_test(diagnosis SOURCES test_diagnosis.cpp LIBS terrafit::diagnosis terrafit::suites terrafit::calibration terrafit::io)
  terrafit_add_test(rig_evidence SOURCES test_rig_evidence.cpp LIBS terrafit::diagnosis terrafit::io)
  # The effects' sub-models and the pipeline's stages one at a time (includes the private src/diagnosis/pipeline.h).
  terrafit_add_test(diagnosis_pipeline SOURCES test_pipeline.cpp LIBS terrafit::diagnosis terrafit::io)
  # Several test conditions diagnosed jointly (joint.h).
  terrafit_add_test(diagnosis_joint SOURCES test_joint.cpp LIBS terrafit::diagnosis terrafit::io)
  terrafit_add_test(diagnosis_verdicts SOURCES test_open_verdicts.cpp LIBS terrafit::diagnosis terrafit::io)
  if(TARGET terrafit::report)  # the report's diagnosis section read from the JSON
    target_link_libraries(test_diagnosis_verdicts PRIVATE terrafit::report)
    target_compile_definitions(test_diagnosis_verdicts PRIVATE TERRAFIT_TEST_HAS_REPORT=1)
  endif()
  if(TARGET terrafit::dem)  # --confirm on a DEM-made suite scenario (test_concealed_dem.cpp, ~15 s)
    terrafit_add_test(concealed_dem SOURCES test_concealed_dem.cpp LIBS terrafit::diagnosis terrafit::suites terrafit::dem terrafit::io)
    target_compile_definitions(test_concealed_dem PRIVATE TERRAFIT_TEST_HAS_DEM=1)
  endif()
  if(TARGET terrafit_cli AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.cpp)
    terrafit_add_test(diagnosis_cli SOURCES test_cli.cpp LIBS terrafit::io)
    target_compile_definitions(test_diagnosis_cli PRIVATE TERRAFIT_CLI="$<TARGET_FILE:terrafit_cli>")
    add_dependencies(test_diagnosis_cli terrafit_cli)
  endif()
endif()
