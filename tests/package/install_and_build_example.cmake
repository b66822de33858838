# ctest package.install_and_build_example: the installed package works without the source tree.
# Installs the build tree into a fresh prefix, configures and builds examples/cpp against it with
# only CMAKE_PREFIX_PATH (no path into the sources), runs the program and checks the pose it prints.
#
#   cmake -DBUILD_DIR=<build> -DSOURCE_DIR=<source> -DWORK_DIR=<scratch folder> -P install_and_build_example.cmake
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "install_and_build_example: -D${var}=... is required")
  endif()
endforeach()

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install_and_build_example: ${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
run("cmake --install" "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}")

# What a user of the package gets: the config, the version file, the CLI, the headers, no source path.
foreach(file lib/cmake/pose6d/pose6dConfig.cmake lib/cmake/pose6d/pose6dConfigVersion.cmake
             lib/cmake/pose6d/pose6dTargets.cmake bin/pose6d include/pose6d/estimate/estimator.hpp
             lib/libpose6d_core.a lib/libpose6d_evaluate.a)
  if(NOT EXISTS "${prefix}/${file}")
    message(FATAL_ERROR "install_and_build_example: ${prefix}/${file} was not installed")
  endif()
endforeach()
file(GLOB target_files "${prefix}/lib/cmake/pose6d/pose6dTargets*.cmake")
foreach(file IN LISTS target_files)
  file(READ "${file}" text)
  string(FIND "${text}" "${SOURCE_DIR}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "install_and_build_example: ${file} names the source tree ${SOURCE_DIR}")
  endif()
endforeach()
run("installed pose6d --version" "${prefix}/bin/pose6d" --version)
if(NOT output MATCHES "pose6d [0-9]+\\.[0-9]+\\.[0-9]+")
  message(FATAL_ERROR "install_and_build_example: pose6d --version printed '${output}'")
endif()

set(example_build "${WORK_DIR}/example")
run("configuring examples/cpp" "${CMAKE_COMMAND}" -S "${SOURCE_DIR}/examples/cpp" -B "${example_build}"
    -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=${prefix}")
run("building examples/cpp" "${CMAKE_COMMAND}" --build "${example_build}")
run("running locate_box" "${example_build}/locate_box")
message(STATUS "locate_box printed:\n${output}")

# The default box scene: 0.200 x 0.120 x 0.080 m; the locator finds it to about a millimetre.
if(NOT output MATCHES "locate: ok, 1 object")
  message(FATAL_ERROR "install_and_build_example: the box was not located:\n${output}")
endif()
if(NOT output MATCHES "box: 0\\.(19[5-9]|20[0-5]) x 0\\.1(1[5-9]|2[0-5]) x 0\\.0(7[5-9]|8[0-5]) m")
  message(FATAL_ERROR "install_and_build_example: extents not 0.200 x 0.120 x 0.080 m within 5 mm:\n${output}")
endif()
if(NOT output MATCHES "centre error [0-4]\\.[0-9] mm")
  message(FATAL_ERROR "install_and_build_example: centre more than 5 mm from the truth:\n${output}")
endif()
# The Python module, when the build has it: installed into the prefix's site folder, and imported
# from there by the interpreter the build used (not from the build tree).
load_cache("${BUILD_DIR}" READ_WITH_PREFIX cache_ POSE6D_PYTHON POSE6D_PYTHON_INSTALL_DIR Python_EXECUTABLE)
if(cache_POSE6D_PYTHON)
  set(site "${prefix}/${cache_POSE6D_PYTHON_INSTALL_DIR}")
  set(python "${cache_Python_EXECUTABLE}")
  if(NOT python)  # the top CMakeLists.txt sets it as a normal variable when it picks /usr/bin/python3
    set(python /usr/bin/python3)
  endif()
  if(NOT EXISTS "${site}/pose6d/__init__.py")
    message(FATAL_ERROR "install_and_build_example: the Python package was not installed in ${site}")
  endif()
  run("importing the installed pose6d" "${CMAKE_COMMAND}" -E env "PYTHONPATH=${site}" "${python}" -c
      "import pose6d\nprint(pose6d.__file__)\nprint(','.join(m.name for m in pose6d.methods()))")  # no ';': CMake splits lists there
  if(NOT output MATCHES "^${site}/pose6d/__init__.py" OR NOT output MATCHES "locate")
    message(FATAL_ERROR "install_and_build_example: the installed module imported wrongly:\n${output}")
  endif()
endif()
file(REMOVE_RECURSE "${WORK_DIR}")
