find_package(yaml-cpp REQUIRED)
add_library(config
  loader/quantity.cc
  loader/train_config.cc
  loader/scenario.cc
  loader/can_map.cc
  loader/dbc.cc
  loader/track_config.cc
  loader/config_dir.cc)
target_include_directories(config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(config PUBLIC models PRIVATE yaml-cpp)
# Default config files are looked up in ./config, $BRAKE_HIL_CONFIG_DIR, the installed share
# directory, then this source tree (loader/config_dir.h).
target_compile_definitions(config PRIVATE BRAKE_HIL_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

# The shipped configuration, installed where DefaultConfigPath looks beside the executable
# (<bin>/../share/brake-hil/config).
include(GNUInstallDirs)
install(DIRECTORY trains scenarios tracks can
        DESTINATION ${CMAKE_INSTALL_DATADIR}/brake-hil/config)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/brake-hil/config)
