# virtual-stand: a locomotive control stand on a CAN interface (STAND_COMMAND sender,
# gauge display). Needs the CAN driver library; skipped until drivers/can builds it.
if(NOT TARGET drivers_can)
  message(STATUS "virtual-stand: target drivers_can not defined yet, not built")
  return()
endif()
find_package(CLI11 REQUIRED)
add_executable(virtual-stand main.cc)
target_link_libraries(virtual-stand PRIVATE drivers_can config CLI11::CLI11)

include(GNUInstallDirs)
install(TARGETS virtual-stand RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
