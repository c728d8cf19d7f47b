# Benchmark programs: each prints its figures (speed as a ratio to a peer measured in the
# same run, and the error beside it). Run them from the build tree: build/bin/<name>.
add_executable(hitlist_bench hitlist_bench.cpp)
target_link_libraries(hitlist_bench PRIVATE smurf::smurf)
target_compile_options(hitlist_bench PRIVATE ${SMURF_WARNINGS})
add_executable(iso_bench iso_bench.cpp)
target_link_libraries(iso_bench PRIVATE smurf::smurf)
target_compile_options(iso_bench PRIVATE ${SMURF_WARNINGS})
add_executable(curvature_bench curvature_bench.cpp)
target_link_libraries(curvature_bench PRIVATE smurf::smurf)
target_compile_options(curvature_bench PRIVATE ${SMURF_WARNINGS})
# Optional peer: teem's gage (Debian libteem-dev), found if installed, never a dependency of
# the library.
find_path(TEEM_INCLUDE_DIR teem/gage.h)
find_library(TEEM_LIBRARY teem)
if(TEEM_INCLUDE_DIR AND TEEM_LIBRARY)
  target_compile_definitions(curvature_bench PRIVATE SMURF_HAVE_TEEM)
  target_include_directories(curvature_bench PRIVATE ${TEEM_INCLUDE_DIR})
  target_link_libraries(curvature_bench PRIVATE ${TEEM_LIBRARY})
  message(STATUS "curvature_bench: comparing against teem's gage (${TEEM_LIBRARY})")
endif()
