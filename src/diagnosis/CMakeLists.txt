# Mismatch diagnosis. Needs the calibration engine and the report layer; the DEM only for --confirm.
set(_diag_deps terrafit::calibration terrafit::geometry terrafit::io nlohmann_json::nlohmann_json)
if(TARGET terrafit::report)
  list(APPEND _diag_deps terrafit::report)
endif()
if(TARGET terrafit::dem)
  list(APPEND _diag_deps terrafit::dem)
endif()
terrafit_add_module(diagnosis DEPENDS ${_diag_deps})
