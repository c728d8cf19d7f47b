# Runs `smurf render` in every mode and checks that each writes a non-empty image.
file(REMOVE_RECURSE "${OUT}")
file(MAKE_DIRECTORY "${OUT}")
foreach(mode contour shaded curvature)
  execute_process(COMMAND "${TOOL}" render --surface torus --mode ${mode} --size 96x64
                          --no-progress -o "${OUT}/${mode}.png"
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "smurf render --mode ${mode} failed (${rc}): ${err}")
  endif()
  file(SIZE "${OUT}/${mode}.png" size)
  if(size LESS 100)
    message(FATAL_ERROR "${OUT}/${mode}.png is only ${size} bytes")
  endif()
endforeach()
# A stream surface (built-in flow), and a bad one: exit code 1 with the message, no file.
execute_process(COMMAND "${TOOL}" render --stream screw --seed 0.3,0,0:1.5,0,0 --time 6.28 --seeds 8
                        --mode contour --size 64x48 --no-progress -o "${OUT}/stream.png"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "smurf render --stream failed (${rc}): ${err}")
endif()
file(SIZE "${OUT}/stream.png" size)
if(size LESS 100)
  message(FATAL_ERROR "${OUT}/stream.png is only ${size} bytes")
endif()
execute_process(COMMAND "${TOOL}" render --stream vortex --seed 0,0,0:1,0,0 --no-progress -o "${OUT}/bad.png"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "unknown flow 'vortex' \\(known: abc")
  message(FATAL_ERROR "smurf render --stream vortex: expected exit 1 and the flow names, got ${rc}: ${err}")
endif()
execute_process(COMMAND "${TOOL}" render --stream screw --seed 0,0,0 --no-progress -o "${OUT}/bad.png"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "--seed: expected at least two points")
  message(FATAL_ERROR "smurf render --seed with one point: expected exit 1 and the message, got ${rc}: ${err}")
endif()
if(EXISTS "${OUT}/bad.png")
  message(FATAL_ERROR "a failed render left ${OUT}/bad.png behind")
endif()
file(GLOB leftovers "${OUT}/.*")
if(leftovers)
  message(FATAL_ERROR "temporary files left behind: ${leftovers}")
endif()
