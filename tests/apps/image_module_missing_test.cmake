# libsmurf_render loads its OpenImageIO codec (libsmurf_oiio.so) from its own folder on the first
# image that needs it. A copy of the library in a folder without the module: `smurf render`
# to .exr must fail with exit code 1 and a message that names the module, and leave no image
# behind; PNG, which smurf writes itself, needs no module.
include("${CMAKE_CURRENT_LIST_DIR}/tool_checks.cmake")
file(REMOVE_RECURSE "${OUT}")
file(MAKE_DIRECTORY "${OUT}/lib")
file(REAL_PATH "${LIB}" real)
get_filename_component(soname "${LIB}" NAME)
file(COPY_FILE "${real}" "${OUT}/lib/${soname}")
tool_run(EXIT 1 NO_FILE "${OUT}/x.exr"
         STDERR "writing image '.*x.exr': the image module could not be loaded \\(.*libsmurf_oiio.so"
         COMMAND ${CMAKE_COMMAND} -E env "LD_LIBRARY_PATH=${OUT}/lib"
                 "${TOOL}" render --surface torus --size 32x24 --no-progress -o "${OUT}/x.exr")
tool_run(EXIT 0 FILE "${OUT}/x.png" MIN_BYTES 100
         COMMAND ${CMAKE_COMMAND} -E env "LD_LIBRARY_PATH=${OUT}/lib"
                 "${TOOL}" render --surface torus --size 32x24 --no-progress -o "${OUT}/x.png")
