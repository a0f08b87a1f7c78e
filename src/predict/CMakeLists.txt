# Sinkage prediction (docs/predict.md). The query path needs no solver; GSL gives the t quantile when a
# Predictor is built, calibration (Ceres) is used only by the terrain library builder.
include(GNUInstallDirs)
terrafit_add_module(predict DEPENDS terrafit::calibration PRIVATE_DEPENDS GSL::gsl nlohmann_json::nlohmann_json)
if(TARGET terrafit_predict)
  # Where the bundled terrain library lives: the installed share/terrafit, then the source tree's data/.
  target_compile_definitions(terrafit_predict PRIVATE
    TERRAFIT_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/terrafit"
    TERRAFIT_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    TERRAFIT_BUILD_DIR="${PROJECT_BINARY_DIR}")
endif()
