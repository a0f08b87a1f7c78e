include(GoogleTest)
# tests/ mirrors src/: one folder per capability, each with its own CMakeLists.txt (suites/: tools/suites;
# layering/: the module layering check of cmake/TerrafitLayering.cmake).
foreach(dir io geometry models calibration predict dem liggghts study report diagnosis suites cli layering)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
