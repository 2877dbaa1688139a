# lcm2csv: an lcm-logger log of `brake-hil run` to the CSV columns `brake-hil simulate` writes
# (rt::CsvHeader), one row every --every s of model time. Reads the log with drivers/lcm's
# reader and the generated types (no liblcm, no network). Usage: lcm2csv LOG [--out CSV]
find_package(CLI11 REQUIRED)
add_executable(lcm2csv lcm2csv.cc)
target_link_libraries(lcm2csv PRIVATE lcm_log lcm_types rt_sim config CLI11::CLI11)

include(GNUInstallDirs)
install(TARGETS lcm2csv RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
