terrafit_add_module(study DEPENDS terrafit::dem terrafit::io nlohmann_json::nlohmann_json PRIVATE_DEPENDS GSL::gsl)
