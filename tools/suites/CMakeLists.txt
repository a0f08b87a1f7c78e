# terrafit::suites: the concealed benchmark's generators (analytic.cpp: `terrafit conceal`; dem_suite.cpp:
# `terrafit conceal --dem`) and its scorer (bench.cpp: `terrafit diagnose-bench`). Used by the CLI, the
# benchmarks and the tests; not part of the library a user links (not in terrafit::terrafit, not installed, no
# header under include/). Headers are included as "suites/<file>.h". docs/architecture.md.
set(_suites_deps terrafit::diagnosis terrafit::geometry terrafit::io terrafit::models nlohmann_json::nlohmann_json)
if(TARGET terrafit::dem)
  list(APPEND _suites_deps terrafit::dem)
endif()
add_library(terrafit_suites STATIC analytic.cpp dem_suite.cpp bench.cpp)
add_library(terrafit::suites ALIAS terrafit_suites)
target_include_directories(terrafit_suites PUBLIC ${PROJECT_SOURCE_DIR}/tools)
target_compile_features(terrafit_suites PUBLIC cxx_std_20)
target_link_libraries(terrafit_suites PUBLIC ${_suites_deps})
if(TARGET terrafit::dem)
  # The DEM-made suite is planned and generated only with the DEM module (else its functions throw InputError).
  target_compile_definitions(terrafit_suites PRIVATE TERRAFIT_SUITES_HAS_DEM=1)
endif()
terrafit_set_warnings(terrafit_suites)
# The joint diagnosis's experiment-design check (slow; a command, not a test: docs/diagnosis.md, 8).
add_executable(terrafit_design_check design_check.cpp)
target_link_libraries(terrafit_design_check PRIVATE terrafit::suites)
terrafit_set_warnings(terrafit_design_check)
