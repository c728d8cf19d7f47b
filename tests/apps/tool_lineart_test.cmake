# Runs `smurf lineart` on a real mesh to SVG and PNG and checks the outputs and a bad call.
file(REMOVE_RECURSE "${OUT}")
file(MAKE_DIRECTORY "${OUT}")
foreach(ext svg png)
  execute_process(COMMAND "${TOOL}" lineart "${DATA}/meshes/elephant.off" --view 1,0,0 --up 0,1,0 --size 200x200
                          --strokes 1500 -o "${OUT}/elephant.${ext}"
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT err MATCHES "smurf lineart: [0-9]+ strokes")
    message(FATAL_ERROR "smurf lineart -o elephant.${ext} failed (${rc}): ${err}")
  endif()
endforeach()
file(READ "${OUT}/elephant.svg" svg LIMIT 200)
if(NOT svg MATCHES "^<\\?xml version=\"1.0\" encoding=\"UTF-8\"\\?>\n<svg ")
  message(FATAL_ERROR "elephant.svg does not start like an SVG file: ${svg}")
endif()
file(SIZE "${OUT}/elephant.png" size)
if(size LESS 1000)
  message(FATAL_ERROR "elephant.png is only ${size} bytes")
endif()
execute_process(COMMAND "${TOOL}" lineart "${DATA}/meshes/elephant.off" --width -1 -o "${OUT}/bad.svg"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "--width: must be positive")
  message(FATAL_ERROR "smurf lineart --width -1: expected exit 1 and the message, got ${rc}: ${err}")
endif()
if(EXISTS "${OUT}/bad.svg")
  message(FATAL_ERROR "a failed lineart left bad.svg behind")
endif()
# Any surface: a volume's iso-surface (the lobster) and a built-in analytic surface, with
# outline strokes in the SVG.
execute_process(COMMAND "${TOOL}" lineart --volume "${DATA}/volumes/lobster_301x324x56_uint8.raw"
                        --raw 301x324x56:uint8:little:1,1,1.4 --iso 50 --kernel bspline --view 0,0,1 --up 0,-1,0
                        --size 200x200 --strokes 1000 --light -1,-1,-1 -o "${OUT}/lobster.svg"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT err MATCHES "smurf lineart: [0-9]+ strokes")
  message(FATAL_ERROR "smurf lineart --volume failed (${rc}): ${err}")
endif()
file(READ "${OUT}/lobster.svg" svg)
string(REGEX MATCH "<g id=\"silhouettes\"[^>]*>\n<polyline" outline "${svg}")
if(NOT outline)
  message(FATAL_ERROR "lobster.svg has no silhouette strokes")
endif()
foreach(call "--surface;torus;--mesh;${DATA}/meshes/elephant.off" "--volume;${DATA}/volumes/nucleon.nrrd")
  execute_process(COMMAND "${TOOL}" lineart ${call} -o "${OUT}/bad2.svg" RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 1 OR NOT err MATCHES "give one surface|--volume needs --iso")
    message(FATAL_ERROR "smurf lineart ${call}: expected exit 1 and a message, got ${rc}: ${err}")
  endif()
endforeach()
