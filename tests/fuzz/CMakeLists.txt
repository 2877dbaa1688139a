# libFuzzer fuzzers (clang, BRAKE_HIL_FUZZ=ON, with BRAKE_HIL_SANITIZE, e.g. address,undefined):
#   fuzz_can_frame  the brake-stand codec, candump parsing and the StandSupervisor (can_frame_fuzzer.cc)
#   fuzz_config     the train, scenario, track, CAN-map and DBC loaders (config_fuzzer.cc)
# Each has a seed corpus in corpus/<name>/ and a ctest test that replays it (fast regression, label
# fuzz); tools/fuzz runs them for a while. The code under test gets libFuzzer's coverage
# instrumentation (-fsanitize=fuzzer-no-link): the loaders, the codec, the candump parser and the
# supervisor, nothing else, so the rest of the tree's tests run as they would without it.
if(NOT BRAKE_HIL_SANITIZE)
  message(FATAL_ERROR "BRAKE_HIL_FUZZ=ON needs BRAKE_HIL_SANITIZE (e.g. address,undefined)")
endif()

set(brake_hil_fuzz_cov -fsanitize=fuzzer-no-link)
target_compile_options(config PRIVATE ${brake_hil_fuzz_cov})
set_source_files_properties(
  ${PROJECT_SOURCE_DIR}/drivers/can/brake_stand_codec.cc
  ${PROJECT_SOURCE_DIR}/drivers/can/replay_source.cc
  DIRECTORY ${PROJECT_SOURCE_DIR}/drivers/can
  PROPERTIES COMPILE_OPTIONS "${brake_hil_fuzz_cov}")
set_source_files_properties(
  ${PROJECT_SOURCE_DIR}/rt/loop/stand_supervisor.cc
  DIRECTORY ${PROJECT_SOURCE_DIR}/rt/loop
  PROPERTIES COMPILE_OPTIONS "${brake_hil_fuzz_cov}")

# Sanitizer settings for the replay tests (the same as .ci/sanitize and tools/fuzz use).
set(brake_hil_fuzz_env
    "ASAN_OPTIONS=halt_on_error=1:detect_leaks=1"
    "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")

# brake_hil_add_fuzzer(NAME SOURCE LIBS...): executable NAME and test NAME_corpus, which runs
# every file of corpus/NAME (minus the fuzz_ prefix) once.
function(brake_hil_add_fuzzer name source)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARGN})
  string(REGEX REPLACE "^fuzz_" "" corpus_name ${name})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus_name})
  file(GLOB inputs CONFIGURE_DEPENDS ${corpus}/*)
  list(LENGTH inputs n)
  if(n EQUAL 0)
    message(FATAL_ERROR "tests/fuzz: ${corpus} is empty")
  endif()
  # Files, not the directory: libFuzzer then runs each input once and writes nothing.
  add_test(NAME ${name}_corpus COMMAND ${name} ${inputs})
  set_tests_properties(${name}_corpus PROPERTIES
    LABELS fuzz
    TIMEOUT 300
    ENVIRONMENT "${brake_hil_fuzz_env}")
endfunction()

# The CAN fuzzer's oracle for the wire format is the shipped DBC, read with the config loader.
brake_hil_add_fuzzer(fuzz_can_frame can_frame_fuzzer.cc rt_loop drivers_can config)
target_compile_definitions(fuzz_can_frame PRIVATE BRAKE_HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
brake_hil_add_fuzzer(fuzz_config config_fuzzer.cc config models rt_loop)
