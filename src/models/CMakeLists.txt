# The model registry (include/terrafit/models/registry.h): Ceres's Jet, header-only here, gives each model's
# automatic-differentiation gradient.
terrafit_add_module(models DEPENDS terrafit::geometry terrafit::io PRIVATE_DEPENDS Ceres::ceres)
