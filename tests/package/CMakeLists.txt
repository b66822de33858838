# The installed package (docs/architecture.md, "Package"): install, build examples/cpp against the
# prefix only, run it. It needs the whole build (everything installed), so it runs in ctest after
# `cmake --build build`; it compiles one small program (about 20 s on the 2-core machine). With the
# Python module built, it also imports the installed module from the prefix.
add_test(NAME package.install_and_build_example
  COMMAND "${CMAKE_COMMAND}" -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_and_build_example
          -P "${CMAKE_CURRENT_SOURCE_DIR}/install_and_build_example.cmake")
set_tests_properties(package.install_and_build_example PROPERTIES TIMEOUT 300)
