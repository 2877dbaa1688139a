# lcmlog-dump: prints the events of an LCM log (.lcmlog, from lcm-logger or file://) and decodes
# brake_hil messages; no liblcm or Python needed. Usage: lcmlog-dump [--summary] FILE
find_package(CLI11 REQUIRED)
add_executable(lcmlog-dump lcmlog_dump.cc)
target_link_libraries(lcmlog-dump PRIVATE lcm_log CLI11::CLI11)

include(GNUInstallDirs)
install(TARGETS lcmlog-dump RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
