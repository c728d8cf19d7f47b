# The installed package, used from outside: for the shared build tree BUILD_DIR and for a
# static build of the same sources made here, install into a temporary prefix, then build and
# run two outside projects against it: tests/package (everything, smurf::smurf) and
# tests/package/core_only (COMPONENTS core). What core_only links is inspected: no Embree,
# no OpenImageIO, no oneTBB, and (shared) no other smurf component.
#   cmake -DBUILD_DIR=... -DSMURF_SOURCE=... -DSOURCE_DIR=tests/package -DWORK_DIR=... -P run_package_test.cmake
file(REMOVE_RECURSE "${WORK_DIR}")

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

# Builds and runs both outside projects against `prefix`; checks what core_only needs.
function(check_install kind prefix)
  foreach(f include/smurf/smurf.h lib/cmake/smurf/smurfConfig.cmake)
    if(NOT EXISTS "${prefix}/${f}")
      message(FATAL_ERROR "${kind} install: not installed: ${f}")
    endif()
  endforeach()
  foreach(project package core_only)
    if(project STREQUAL "package")
      set(src "${SOURCE_DIR}")
      set(exe package_check)
    else()
      set(src "${SOURCE_DIR}/core_only")
      set(exe core_only)
    endif()
    set(bin "${WORK_DIR}/${kind}-${project}")
    run("${kind}: configuring ${project}" "${CMAKE_COMMAND}" -S "${src}" -B "${bin}"
        "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_BUILD_TYPE=Release)
    run("${kind}: building ${project}" "${CMAKE_COMMAND}" --build "${bin}")
    run("${kind}: running ${exe}" "${bin}/${exe}" "${SMURF_SOURCE}/data/formats/dicom_ct")
    message(STATUS "${kind}: ${run_output}")
  endforeach()
  run("${kind}: readelf" readelf -d "${WORK_DIR}/${kind}-core_only/core_only")
  string(REGEX MATCHALL "Shared library: \\[[^]]*\\]" needed "${run_output}")
  message(STATUS "${kind}: core_only needs ${needed}")
  set(forbidden "embree" "OpenImageIO" "tbb" "smurf_mesh" "smurf_render" "smurf_volume" "smurf_npr")
  foreach(lib IN LISTS forbidden)
    if(needed MATCHES "${lib}")
      message(FATAL_ERROR "${kind}: a program using only smurf::core links ${lib}: ${needed}")
    endif()
  endforeach()
  if(kind STREQUAL "shared" AND NOT needed MATCHES "smurf_core")
    message(FATAL_ERROR "shared: core_only does not link libsmurf_core: ${needed}")
  endif()
endfunction()

# Shared: the build tree under test.
set(shared "${WORK_DIR}/shared-prefix")
run("cmake --install (shared)" "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${shared}")
check_install(shared "${shared}")
if(PYTHON)  # the installed Python package imports from the prefix, with no build tree around
  set(site "${shared}/lib/python3/dist-packages")
  if(NOT EXISTS "${site}/smurf/__init__.py")
    message(FATAL_ERROR "shared install: the Python package is not in ${site}/smurf")
  endif()
  run("the installed Python module" ${CMAKE_COMMAND} -E env "PYTHONPATH=${site}" "${PYTHON}" -c
      "import smurf\nt = smurf.AnaSmurf.torus(2.0, 0.5).first_hits([-5.0, 0, 0], [1.0, 0, 0]).t[0]\nprint(smurf.__file__, abs(t - 2.5) < 1e-12)")
  if(NOT run_output MATCHES "^${site}/smurf/__init__.py True")
    message(FATAL_ERROR "the installed Python module answered: ${run_output}")
  endif()
  message(STATUS "shared: ${run_output}")
endif()
run("the installed tool" "${shared}/bin/smurf" surfaces)
if(NOT run_output MATCHES "tanglecube")
  message(FATAL_ERROR "the installed tool does not list the surfaces: ${run_output}")
endif()

# Static: the library alone from the same sources.
set(static "${WORK_DIR}/static-prefix")
run("configuring the static build" "${CMAKE_COMMAND}" -S "${SMURF_SOURCE}" -B "${WORK_DIR}/static-build"
    -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=OFF -DSMURF_BUILD_TESTS=OFF -DSMURF_BUILD_EXAMPLES=OFF
    -DSMURF_BUILD_BENCH=OFF -DSMURF_BUILD_TOOL=OFF -DSMURF_BUILD_PYTHON=OFF)
cmake_host_system_information(RESULT cores QUERY NUMBER_OF_LOGICAL_CORES)
run("building the static library" "${CMAKE_COMMAND}" --build "${WORK_DIR}/static-build" -j ${cores})
run("cmake --install (static)" "${CMAKE_COMMAND}" --install "${WORK_DIR}/static-build" --prefix "${static}")
check_install(static "${static}")
