# Tests of tools/: shell tests that need a vcan0 run through tools/vcan-sandbox (label vcan).
add_executable(sleep_lateness_probe sleep_lateness_probe.cc)

add_test(NAME vcan_sandbox_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vcan_sandbox_test.sh $<TARGET_FILE:sleep_lateness_probe>)
# Its 1 ms sleep-lateness bounds are loose (mean < 5 ms): measured mean 0.2-0.6 ms alone, 32 ms
# beside another UML guest on 2 busy cores.
set_tests_properties(vcan_sandbox_test PROPERTIES
  LABELS vcan
  TIMEOUT 600
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  ENVIRONMENT "BRAKE_HIL_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

if(TARGET virtual-stand)
  add_test(NAME virtual_stand_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/virtual_stand_test.sh $<TARGET_FILE:virtual-stand>)
  set_tests_properties(virtual_stand_test PROPERTIES
    LABELS vcan
    TIMEOUT 600
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    ENVIRONMENT "BRAKE_HIL_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
