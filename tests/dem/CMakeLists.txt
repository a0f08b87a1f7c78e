terrafit_add_test(dem
  SOURCES test_contact.cpp test_system.cpp test_scenario.cpp test_bulk.cpp
  LIBS terrafit::dem
  TIMEOUT 120)
