# libsmurf_volume loads the side of a reader that needs a heavy library (OpenVDB: libsmurf_vdb.so,
# GDCM: libsmurf_dicom.so) from its own folder on the first file that needs it, so that nothing
# else pays for loading that library. Checked three ways:
# - the tool does not need the heavy library to start (its runtime dependencies do not name it);
# - a copy of libsmurf_volume in a folder without the module: `smurf render` of INPUT must fail
#   with exit code 1 and a message that names the input and the module, and leave no image
#   behind;
# - from the same folder a NIfTI volume, which needs no module, still renders.
#   cmake -DTOOL=... -DLIB=<libsmurf_volume.so.N> -DDATA=<source>/data -DOUT=... -DHEAVY=<regex>
#         -DMODULE=<file> -DWHAT="the OpenVDB module" -DINPUT=<file> -DNAME=<its name> -DISO=<value>
#         -P module_missing_test.cmake
include("${CMAKE_CURRENT_LIST_DIR}/tool_checks.cmake")
file(GET_RUNTIME_DEPENDENCIES EXECUTABLES "${TOOL}" RESOLVED_DEPENDENCIES_VAR needed
     PRE_EXCLUDE_REGEXES "^libc\\.so" "^libm\\.so" "^ld-linux")
foreach(lib IN LISTS needed)
  if(lib MATCHES "${HEAVY}")
    message(FATAL_ERROR "${TOOL} loads ${lib} at start-up; it belongs in ${MODULE}")
  endif()
endforeach()
file(REMOVE_RECURSE "${OUT}")
file(MAKE_DIRECTORY "${OUT}/lib")
file(REAL_PATH "${LIB}" real)
get_filename_component(soname "${LIB}" NAME)
file(COPY_FILE "${real}" "${OUT}/lib/${soname}")
tool_run(EXIT 1 NO_FILE "${OUT}/x.png"
         STDERR "${NAME}': ${WHAT} could not be loaded \\(.*${MODULE}"
         COMMAND ${CMAKE_COMMAND} -E env "LD_LIBRARY_PATH=${OUT}/lib"
                 "${TOOL}" render --volume "${INPUT}" --iso ${ISO} --size 32x24 --no-progress -o "${OUT}/x.png")
tool_run(EXIT 0 FILE "${OUT}/y.png" MIN_BYTES 100
         COMMAND ${CMAKE_COMMAND} -E env "LD_LIBRARY_PATH=${OUT}/lib"
                 "${TOOL}" render --volume "${DATA}/volumes/skull_64.nii.gz" --iso 2.9 --size 32x24 --no-progress
                 -o "${OUT}/y.png")
