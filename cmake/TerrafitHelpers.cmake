# Warnings as a named list, applied per target (fmt/Ceres habit).
set(TERRAFIT_WARNINGS -Wall -Wextra -Wpedantic)
# GCC 12 reports false -Wrestrict positives inside std::string at -O2/-O3 (GCC bug 105329); keep the rest.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND TERRAFIT_WARNINGS -Wno-restrict)
endif()
set_property(GLOBAL PROPERTY TERRAFIT_ALL_MODULES "")

function(terrafit_set_warnings target)
  target_compile_options(${target} PRIVATE ${TERRAFIT_WARNINGS})
  if(TERRAFIT_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(TERRAFIT_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
endfunction()

# terrafit_add_module(NAME SOURCES ... DEPENDS ...): one static library per capability folder.
# Without SOURCES, every *.cpp of the calling folder is taken.
function(terrafit_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPENDS;PRIVATE_DEPENDS" ${ARGN})
  if(NOT ARG_SOURCES)
    file(GLOB ARG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  endif()
  if(NOT ARG_SOURCES)
    message(STATUS "terrafit: module '${name}' has no sources yet; skipped")
    return()
  endif()
  add_library(terrafit_${name} STATIC ${ARG_SOURCES})
  add_library(terrafit::${name} ALIAS terrafit_${name})
  target_include_directories(terrafit_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_features(terrafit_${name} PUBLIC cxx_std_20)
  target_link_libraries(terrafit_${name} PUBLIC ${ARG_DEPENDS} PRIVATE ${ARG_PRIVATE_DEPENDS})
  set_target_properties(terrafit_${name} PROPERTIES EXPORT_NAME ${name})
  terrafit_set_warnings(terrafit_${name})
  set_property(GLOBAL APPEND PROPERTY TERRAFIT_ALL_MODULES terrafit_${name})
  # The module links, for the layering check (cmake/TerrafitLayering.cmake).
  set(_mods "")
  foreach(d IN LISTS ARG_DEPENDS ARG_PRIVATE_DEPENDS)
    if(d MATCHES "^terrafit::(.+)$")
      list(APPEND _mods ${CMAKE_MATCH_1})
    endif()
  endforeach()
  set_property(GLOBAL APPEND PROPERTY TERRAFIT_LAYERING_MODULES ${name})
  set_property(GLOBAL PROPERTY TERRAFIT_LAYERING_DEPS_${name} ${_mods})
endfunction()

# terrafit_add_test(NAME SOURCES ... LIBS ...): one GoogleTest executable, tests discovered by ctest.
function(terrafit_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(test_${name} ${ARG_SOURCES})
  target_link_libraries(test_${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(test_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(test_${name} PRIVATE
    TERRAFIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TERRAFIT_BINARY_DIR="${PROJECT_BINARY_DIR}"
    TERRAFIT_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  terrafit_set_warnings(test_${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${name};${ARG_LABELS}")
endfunction()
