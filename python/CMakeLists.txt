# The Python package pose6d: python/pose6d/*.py + the compiled extension pose6d._pose6d, laid out in
# ${CMAKE_BINARY_DIR}/python/pose6d so that `PYTHONPATH=build/python /usr/bin/python3 -c "import pose6d"`
# works from the build tree, and installed into the prefix's Python site folder.
# The bindings parse, call the library and convert; they hold no algorithm (docs/architecture.md).

set(PYBIND11_FINDPYTHON ON)  # pybind11 finds Python through CMake's FindPython (Python_EXECUTABLE)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(package_dir "${CMAKE_BINARY_DIR}/python/pose6d")
file(GLOB binding_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
pybind11_add_module(pose6d_python ${binding_sources})
target_link_libraries(pose6d_python PRIVATE pose6d::pose6d)
target_compile_options(pose6d_python PRIVATE ${POSE6D_WARNINGS})
set_target_properties(pose6d_python PROPERTIES OUTPUT_NAME _pose6d LIBRARY_OUTPUT_DIRECTORY "${package_dir}")

# The pure-Python files and the type stubs, copied beside the extension (a copy, not a link, so that
# the build tree's package is what `cmake --install` installs).
file(GLOB package_files CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/pose6d/*.py"
     "${CMAKE_CURRENT_SOURCE_DIR}/pose6d/*.pyi" "${CMAKE_CURRENT_SOURCE_DIR}/pose6d/py.typed")
set(copied "")
foreach(file IN LISTS package_files)
  get_filename_component(name "${file}" NAME)
  add_custom_command(OUTPUT "${package_dir}/${name}"
    COMMAND "${CMAKE_COMMAND}" -E copy_if_different "${file}" "${package_dir}/${name}"
    DEPENDS "${file}" COMMENT "Copying python/pose6d/${name}" VERBATIM)
  list(APPEND copied "${package_dir}/${name}")
endforeach()
add_custom_target(pose6d_python_files ALL DEPENDS ${copied})
add_dependencies(pose6d_python pose6d_python_files)

# Debian's python3 searches <prefix>/lib/python3/dist-packages for /usr and
# <prefix>/lib/python3.X/dist-packages for /usr/local; elsewhere the same path is for PYTHONPATH.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(site_default "lib/python3/dist-packages")
else()
  set(site_default "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages")
endif()
set(POSE6D_PYTHON_INSTALL_DIR "${site_default}" CACHE PATH
    "Where `cmake --install` puts the pose6d Python package, relative to the prefix")
install(TARGETS pose6d_python LIBRARY DESTINATION "${POSE6D_PYTHON_INSTALL_DIR}/pose6d")
install(FILES ${package_files} DESTINATION "${POSE6D_PYTHON_INSTALL_DIR}/pose6d")

if(POSE6D_BUILD_TESTS)
  # pytest over python/tests and the examples, with the build tree's package and CLI.
  set(test_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "POSE6D_CLI=$<TARGET_FILE:pose6d_cli>"
      "POSE6D_SHARED_DATA=${POSE6D_SHARED_DATA}" "POSE6D_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  add_test(NAME python.pytest
    COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/tests")
  set_tests_properties(python.pytest PROPERTIES ENVIRONMENT "${test_env}" TIMEOUT 900)
endif()
