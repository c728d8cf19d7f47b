find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per unit, mirroring src/. Tests are discovered individually so that ctest
# names the failing case.
function(smurf_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE smurf::smurf GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${SMURF_WARNINGS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "SMURF_DATA_DIR=${SMURF_DATA_DIR}")
endfunction()

smurf_test(core_test core/core_test.cpp)
smurf_test(math_test math/interval_test.cpp math/jet_test.cpp)
smurf_test(implicit_test analytic/implicit_test.cpp)
smurf_test(parametric_test analytic/parametric_test.cpp)
