terrafit_add_test(dem
  SOURCES test_contact.cpp test_system.cpp test_scenario.cpp test_bulk.cpp test_presets.cpp
  LIBS terrafit::dem
  TIMEOUT 120)
