terrafit_add_test(predict SOURCES test_predictor.cpp test_from_fit.cpp test_registry.cpp LIBS terrafit::predict GSL::gsl
  TIMEOUT 120)

# CLI tests run the built binary: exit codes 0 / 2, JSON output, no partial output.
if(TARGET terrafit_cli)
  terrafit_add_test(predict_cli SOURCES test_cli.cpp LIBS terrafit::predict TIMEOUT 120)
  target_compile_definitions(test_predict_cli PRIVATE TERRAFIT_CLI="$<TARGET_FILE:terrafit_cli>")
  add_dependencies(test_predict_cli terrafit_cli)
endif()

# Packaging: install into a temporary prefix, build docs/examples/planner against it and run it.
# Needs the whole project built (ctest after `cmake --build`), as `cmake --install` does.
if(TERRAFIT_INSTALL)
  add_test(NAME predict.InstalledPackageBuildsAndRunsPlannerExample
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK_DIR=${PROJECT_BINARY_DIR}/planner-consumer-test -DGENERATOR=${CMAKE_GENERATOR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.cmake)
  set_tests_properties(predict.InstalledPackageBuildsAndRunsPlannerExample PROPERTIES
    TIMEOUT 300 LABELS "predict;install" RUN_SERIAL TRUE)
endif()
