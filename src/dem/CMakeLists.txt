terrafit_add_module(dem DEPENDS terrafit::geometry terrafit::io Eigen3::Eigen nlohmann_json::nlohmann_json
  OpenMP::OpenMP_CXX)
