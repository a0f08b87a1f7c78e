# The module layering check (cmake/TerrafitLayering.cmake) on a small tree made by the test, and on this tree.
terrafit_add_test(layering SOURCES test_layering.cpp LIBS terrafit::io)
target_compile_definitions(test_layering PRIVATE TERRAFIT_CMAKE_COMMAND="${CMAKE_COMMAND}")
