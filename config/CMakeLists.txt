find_package(yaml-cpp REQUIRED)
add_library(config
  loader/quantity.cc
  loader/train_config.cc
  loader/scenario.cc
  loader/can_map.cc
  loader/dbc.cc
  loader/track_config.cc)
target_include_directories(config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(config PUBLIC models PRIVATE yaml-cpp)
