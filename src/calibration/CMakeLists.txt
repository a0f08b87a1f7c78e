terrafit_add_module(calibration DEPENDS terrafit::models terrafit::geometry terrafit::io Eigen3::Eigen
  nlohmann_json::nlohmann_json PRIVATE_DEPENDS Ceres::ceres GSL::gsl)
