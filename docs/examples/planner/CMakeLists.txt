# A legged-robot planner that uses an installed terrafit: find_package + terrafit::terrafit, nothing else.
#   cmake -S docs/examples/planner -B build-planner -DCMAKE_PREFIX_PATH=/opt/terrafit
#   cmake --build build-planner && ./build-planner/planner
cmake_minimum_required(VERSION 3.20)
project(terrafit_planner_example LANGUAGES CXX)

find_package(terrafit 0.1 REQUIRED)

add_executable(planner planner.cpp)
target_link_libraries(planner PRIVATE terrafit::terrafit)
target_compile_features(planner PRIVATE cxx_std_20)
# The installed terrain library, as the package reports it (terrafit_DATA_DIR = <prefix>/share/terrafit).
target_compile_definitions(planner PRIVATE PLANNER_TERRAIN_LIBRARY="${terrafit_DATA_DIR}/terrain/han2020.json")
