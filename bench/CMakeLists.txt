# Benchmark programs: each prints its figures (speed as a ratio to a peer measured in the
# same run, and the error beside it). Run them from the build tree: build/bin/<name>.
add_executable(hitlist_bench hitlist_bench.cpp)
target_link_libraries(hitlist_bench PRIVATE smurf::smurf)
target_compile_options(hitlist_bench PRIVATE ${SMURF_WARNINGS})
