# Runs `smurf lineart` on the sample data of data/ (a real mesh and a CT volume) to SVG and PNG
# and checks the outputs and a bad call.
include("${CMAKE_CURRENT_LIST_DIR}/tool_checks.cmake")
file(REMOVE_RECURSE "${OUT}")
file(MAKE_DIRECTORY "${OUT}")
foreach(ext svg png)
  tool_run(EXIT 0 STDERR "smurf lineart: [0-9]+ strokes" FILE "${OUT}/elephant.${ext}" MIN_BYTES 1000
           COMMAND "${TOOL}" lineart "${DATA}/meshes/elephant.off" --view 1,0,0 --up 0,1,0 --size 200x200
                   --strokes 1500 -o "${OUT}/elephant.${ext}")
endforeach()
file(READ "${OUT}/elephant.svg" svg LIMIT 200)
if(NOT svg MATCHES "^<\\?xml version=\"1.0\" encoding=\"UTF-8\"\\?>\n<svg ")
  message(FATAL_ERROR "elephant.svg does not start like an SVG file: ${svg}")
endif()
# --timing's phases, and the same bytes from -j 1 and -j 2 (tone-driven hatching: the one
# line-art path with a sequential loop, between parallel ones).
foreach(j 1 2)
  tool_run(EXIT 0 STDERR "seconds: surface [0-9.]+, strokes [0-9.]+, output [0-9.]+" FILE "${OUT}/j${j}.svg" MIN_BYTES 1000
           COMMAND "${TOOL}" lineart "${DATA}/meshes/elephant.off" --view 1,0,0 --up 0,1,0 --size 200x200 --tone
                   --no-progress --timing -j ${j} -o "${OUT}/j${j}.svg")
endforeach()
file(SHA256 "${OUT}/j1.svg" one)
file(SHA256 "${OUT}/j2.svg" two)
if(NOT one STREQUAL two)
  message(FATAL_ERROR "lineart -j 1 and -j 2 wrote different SVGs")
endif()
tool_run(EXIT 2 STDERR "--width: must be positive" NO_FILE "${OUT}/bad.svg"
         COMMAND "${TOOL}" lineart "${DATA}/meshes/elephant.off" --width -1 -o "${OUT}/bad.svg")
# Any surface: a volume's iso-surface (the CT skull, NIfTI) and a built-in analytic surface,
# with outline strokes in the SVG.
tool_run(EXIT 0 STDERR "smurf lineart: [0-9]+ strokes"
         COMMAND "${TOOL}" lineart --volume "${DATA}/volumes/skull_64.nii.gz" --iso 2.9 --kernel bspline
                 --size 200x200 --strokes 1000 -o "${OUT}/skull.svg")
file(READ "${OUT}/skull.svg" svg)
string(REGEX MATCH "<g id=\"silhouettes\"[^>]*>\n<polyline" outline "${svg}")
if(NOT outline)
  message(FATAL_ERROR "skull.svg has no silhouette strokes")
endif()
foreach(call "--surface;torus;--mesh;${DATA}/meshes/elephant.off" "--volume;${DATA}/volumes/heart.vti")
  tool_run(EXIT 2 STDERR "give one surface|--volume needs --iso" NO_FILE "${OUT}/bad2.svg"
           COMMAND "${TOOL}" lineart ${call} -o "${OUT}/bad2.svg")
endforeach()
# --min-loop reaches the outlines: the torus seen from the default view has a closed outer
# silhouette and an open inner one; loops under a metre leave the open one alone.
foreach(loop 5 1000)
  tool_run(EXIT 0 STDERR "smurf lineart: [0-9]+ strokes" FILE "${OUT}/torus_loop${loop}.svg" MIN_BYTES 500
           COMMAND "${TOOL}" lineart --surface torus --size 200x200 --strokes 200 --no-progress --min-loop ${loop}
                   -o "${OUT}/torus_loop${loop}.svg")
  file(READ "${OUT}/torus_loop${loop}.svg" svg)
  string(REGEX MATCH "<g id=\"silhouettes\"[^>]*>[^g]*</g>" group "${svg}")
  string(REGEX MATCHALL "<polyline" lines "${group}")
  list(LENGTH lines silhouettes${loop})
endforeach()
if(NOT silhouettes5 EQUAL 2 OR NOT silhouettes1000 EQUAL 1)
  message(FATAL_ERROR "torus silhouettes: ${silhouettes5} with --min-loop 5, ${silhouettes1000} with 1000 (expected 2 and 1)")
endif()
tool_run(EXIT 2 STDERR "--min-loop" NO_FILE "${OUT}/bad3.svg"
         COMMAND "${TOOL}" lineart --surface torus --min-loop -1 -o "${OUT}/bad3.svg")
# --tone-error: the tone error's line, and its phase in --timing.
tool_run(EXIT 0 STDERR "tone error [0-9]+\\.[0-9]+, bias [-+][0-9]+\\.[0-9]+ \\([1-9][0-9]* tiles of 16 x 16 px on the surface\\)"
         FILE "${OUT}/torus_tone.svg" MIN_BYTES 500
         COMMAND "${TOOL}" lineart --surface torus --size 200x200 --tone --no-progress --tone-error -o "${OUT}/torus_tone.svg")
tool_run(EXIT 0 STDERR "output [0-9.]+, tone error [0-9.]+"
         COMMAND "${TOOL}" lineart --surface torus --size 120x120 --tone --no-progress --tone-error --timing
                 -o "${OUT}/torus_tone2.svg")
