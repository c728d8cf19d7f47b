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
file(GLOB leftovers "${OUT}/.*")
if(leftovers)
  message(FATAL_ERROR "temporary files left behind: ${leftovers}")
endif()
