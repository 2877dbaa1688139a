# candecode: candump output decoded through a DBC (default config/can/brake-stand.dbc).
# Tested by tests/drivers/can (golden inputs in tests/drivers/can/candecode/).
find_package(CLI11 REQUIRED)
add_executable(candecode candecode.cc)
target_link_libraries(candecode PRIVATE config drivers_can CLI11::CLI11)

include(GNUInstallDirs)
install(TARGETS candecode RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
