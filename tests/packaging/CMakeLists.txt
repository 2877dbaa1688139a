# `cmake --install` into a temporary prefix and the installed brake-hil run from a directory
# without config/: the files land where they should and the installed program finds its
# installed config (share/brake-hil/config), not the source tree. Non-root, changes nothing
# outside its temporary directory. About 10 s.
add_test(NAME packaging_install_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_COMMAND} ${CMAKE_BINARY_DIR}
          ${PROJECT_SOURCE_DIR})
set_tests_properties(packaging_install_test PROPERTIES LABELS packaging TIMEOUT 180)
