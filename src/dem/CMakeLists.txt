terrafit_add_module(dem DEPENDS terrafit::geometry terrafit::io Eigen3::Eigen nlohmann_json::nlohmann_json
  OpenMP::OpenMP_CXX)
# The force loop's square roots need no errno (bit-identical results, +1 % throughput: docs/dem.md).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(system.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
endif()
