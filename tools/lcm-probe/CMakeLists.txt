# lcm-probe: a separate-process LCM subscriber that writes one CSV row per brake_hil message
# and prints per-channel counts and rates (tests, users). Usage:
#   lcm-probe --lcm-url URL --duration 10 [--csv out.csv] [--channels REGEX]
find_package(CLI11 REQUIRED)
add_executable(lcm-probe lcm_probe.cc)
target_link_libraries(lcm-probe PRIVATE drivers_lcm lcm_log CLI11::CLI11)

# lcm-test-publisher: synthetic brake_hil messages (checks lcm-probe, lcm-spy, lcm-logger
# without the emulator).
add_executable(lcm-test-publisher lcm_test_publisher.cc)
target_link_libraries(lcm-test-publisher PRIVATE drivers_lcm CLI11::CLI11)

include(GNUInstallDirs)
install(TARGETS lcm-probe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
