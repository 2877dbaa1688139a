find_package(CLI11 REQUIRED)
# The brake-hil executable. `simulate` runs the models offline as fast as possible; the
# real-time loop (`run`) arrives with issue 3.
add_library(rt_sim STATIC sim/simulate.cc sim/csv_writer.cc)
target_include_directories(rt_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rt_sim PUBLIC models config)

# The real-time loop library (issue 3).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/loop/CMakeLists.txt)
  add_subdirectory(loop)
endif()

add_executable(brake-hil main.cc)
target_link_libraries(brake-hil PRIVATE rt_sim CLI11::CLI11)
target_compile_definitions(brake-hil PRIVATE BRAKE_HIL_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
