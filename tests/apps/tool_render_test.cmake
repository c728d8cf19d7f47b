# Runs `smurf render` in every mode and checks that each writes a non-empty image.
include("${CMAKE_CURRENT_LIST_DIR}/tool_checks.cmake")
file(REMOVE_RECURSE "${OUT}")
file(MAKE_DIRECTORY "${OUT}")
foreach(mode contour shaded curvature)
  tool_run(EXIT 0 FILE "${OUT}/${mode}.png" MIN_BYTES 100
           COMMAND "${TOOL}" render --surface torus --mode ${mode} --size 96x64 --no-progress -o "${OUT}/${mode}.png")
endforeach()
# --timing: the phases on stderr, one line; and -j 1 and -j 2 write the same bytes.
tool_run(EXIT 0 FILE "${OUT}/j1.png" MIN_BYTES 100
         STDERR "seconds: surface [0-9.]+, render [0-9.]+, output [0-9.]+"
         COMMAND "${TOOL}" render --surface torus --size 96x64 --no-progress --timing -j 1 -o "${OUT}/j1.png")
tool_run(EXIT 0 FILE "${OUT}/j2.png" MIN_BYTES 100
         COMMAND "${TOOL}" render --surface torus --size 96x64 --no-progress -j 2 -o "${OUT}/j2.png")
file(SHA256 "${OUT}/j1.png" one)
file(SHA256 "${OUT}/j2.png" two)
if(NOT one STREQUAL two)
  message(FATAL_ERROR "render -j 1 and -j 2 wrote different images")
endif()
# A stream surface (built-in flow), and bad options: exit code 2 (a usage error) with the message, no file.
tool_run(EXIT 0 FILE "${OUT}/stream.png" MIN_BYTES 100
         COMMAND "${TOOL}" render --stream screw --seed 0.3,0,0:1.5,0,0 --time 6.28 --seeds 8
                 --mode contour --size 64x48 --no-progress -o "${OUT}/stream.png")
tool_run(EXIT 2 STDERR "unknown flow 'vortex' \\(known: abc" NO_FILE "${OUT}/bad.png"
         COMMAND "${TOOL}" render --stream vortex --seed 0,0,0:1,0,0 --no-progress -o "${OUT}/bad.png")
tool_run(EXIT 2 STDERR "--seed: expected at least two points" NO_FILE "${OUT}/bad.png"
         COMMAND "${TOOL}" render --stream screw --seed 0,0,0 --no-progress -o "${OUT}/bad.png")
file(GLOB leftovers "${OUT}/.*")
if(leftovers)
  message(FATAL_ERROR "temporary files left behind: ${leftovers}")
endif()
