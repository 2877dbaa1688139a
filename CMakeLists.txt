cmake_minimum_required(VERSION 3.25)
project(brake_hil VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
option(BRAKE_HIL_WERROR "Treat warnings as errors" ON)
option(BRAKE_HIL_BUILD_TESTS "Build tests and benchmarks" ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(BRAKE_HIL_WERROR)
  add_compile_options(-Werror)
endif()

# Link-time optimisation in Release: the coupled step calls small functions across the model
# translation units (CCU rates, orifice flows) once per car per stage.
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  include(CheckIPOSupported)
  check_ipo_supported(RESULT brake_hil_ipo OUTPUT brake_hil_ipo_msg)
  if(brake_hil_ipo)
    set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
  endif()
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Layering (enforced by target links): models -> Eigen only; config -> models + yaml-cpp;
# rt -> models + config (+ drivers later); tools -> whatever they drive.
add_subdirectory(models)
add_subdirectory(config)
add_subdirectory(drivers)
add_subdirectory(rt)
add_subdirectory(tools)

if(BRAKE_HIL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
