# config tests: the loaders, the shipped files under config/, and the bad fixtures in bad/.
# quantity_test includes config/loader/quantity.h (yaml-cpp types), so it links yaml-cpp too.
brake_hil_add_gtest(config_quantity_test SOURCES quantity_test.cc LIBS config yaml-cpp
                    LABELS config)
brake_hil_add_gtest(config_train_test SOURCES train_config_test.cc LIBS config models
                    LABELS config)
brake_hil_add_gtest(config_scenario_test SOURCES scenario_test.cc LIBS config models
                    LABELS config)
brake_hil_add_gtest(config_can_map_test SOURCES can_map_test.cc LIBS config LABELS config can)
brake_hil_add_gtest(config_dbc_test SOURCES dbc_test.cc LIBS config LABELS config can)
brake_hil_add_gtest(config_track_test SOURCES track_config_test.cc LIBS config models
                    LABELS config)
# The key reference in config/README.md against the loaders (own main: --print-keys).
add_executable(config_reference_test config_reference_test.cc)
target_link_libraries(config_reference_test PRIVATE config models GTest::gtest)
target_compile_definitions(config_reference_test PRIVATE BRAKE_HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME config_reference_test COMMAND config_reference_test)
set_tests_properties(config_reference_test PROPERTIES LABELS config
                     WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
