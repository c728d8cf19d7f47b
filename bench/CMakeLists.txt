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
# Optional peer: OpenVDB (Debian libopenvdb-dev ships no CMake config; it needs boost's
# headers and Imath).
find_path(OPENVDB_INCLUDE_DIR openvdb/openvdb.h)
find_path(BOOST_CONVERSION_DIR boost/numeric/conversion/conversion_traits.hpp)
find_library(OPENVDB_LIBRARY openvdb)
find_library(IMATH_LIBRARY NAMES Imath-3_1 Imath)
if(OPENVDB_INCLUDE_DIR AND BOOST_CONVERSION_DIR AND OPENVDB_LIBRARY AND IMATH_LIBRARY)
  target_compile_definitions(iso_bench PRIVATE SMURF_HAVE_OPENVDB)
  target_include_directories(iso_bench SYSTEM PRIVATE ${OPENVDB_INCLUDE_DIR})
  target_link_libraries(iso_bench PRIVATE ${OPENVDB_LIBRARY} ${IMATH_LIBRARY} TBB::tbb)
  message(STATUS "iso_bench: comparing against OpenVDB (${OPENVDB_LIBRARY})")
endif()
