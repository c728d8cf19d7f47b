cmake_minimum_required(VERSION 3.20)
project(smurf VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "One interface to every kind of surface: ray hits, normals, curvature")

# The targets carry their own C++20 requirement (compile features); a parent project that
# adds smurf with add_subdirectory keeps its own build type, flags and output folders, and
# gets no tests, examples or benchmarks unless it asks for them.
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  find_program(CCACHE_PROGRAM ccache)
  if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
    set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  endif()
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
  set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
endif()

option(BUILD_SHARED_LIBS "Build smurf as shared libraries" ON)
option(SMURF_BUILD_TESTS "Build the unit tests" ${PROJECT_IS_TOP_LEVEL})
option(SMURF_BUILD_EXAMPLES "Build the example programs" ${PROJECT_IS_TOP_LEVEL})
option(SMURF_BUILD_BENCH "Build the benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(SMURF_BUILD_TOOL "Build the smurf command-line tool" ON)
set(SMURF_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the real datasets (tests skip only when it is absent and CI is not set)")

# The Python module, on when Debian's interpreter, pybind11 and NumPy are there (the setup
# script installs them): built for /usr/bin/python3 unless Python_EXECUTABLE says otherwise.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(smurf_python_found OFF)
find_package(Python 3.9 COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy" RESULT_VARIABLE smurf_numpy_rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(pybind11_FOUND AND smurf_numpy_rc EQUAL 0)
    set(smurf_python_found ON)
  endif()
endif()
option(SMURF_BUILD_PYTHON "Build the Python module (pybind11, NumPy)" ${smurf_python_found})
if(SMURF_BUILD_PYTHON AND NOT smurf_python_found)
  message(FATAL_ERROR "SMURF_BUILD_PYTHON needs Python ${Python_EXECUTABLE} with NumPy and pybind11 "
                      "(Debian: pybind11-dev python3-dev python3-numpy; scripts/setup-debian.sh installs them)")
endif()
if(SMURF_BUILD_PYTHON AND NOT BUILD_SHARED_LIBS)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # static libraries linked into the extension module
endif()

include(GNUInstallDirs)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(glm CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

# Warnings for our own targets only (never exported to users).
set(SMURF_WARNINGS -Wall -Wextra -Wpedantic)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports -Wrestrict falsely on std::string concatenation (GCC bug 105329).
  list(APPEND SMURF_WARNINGS -Wno-restrict)
endif()

add_subdirectory(src)
if(SMURF_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(SMURF_BUILD_TOOL OR SMURF_BUILD_TESTS)
  add_subdirectory(apps)
endif()
if(SMURF_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(SMURF_BUILD_BENCH)
  find_package(benchmark CONFIG QUIET)
  add_subdirectory(bench)
endif()
if(SMURF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# --- installable package: smurf::smurf -------------------------------------------------
include(CMakePackageConfigHelpers)
install(DIRECTORY include/smurf DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
get_property(smurf_components GLOBAL PROPERTY SMURF_COMPONENTS)
install(TARGETS ${smurf_components} smurf EXPORT smurfTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(TARGET smurf_tool)
  install(TARGETS smurf_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
set(SMURF_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/smurf)
install(EXPORT smurfTargets NAMESPACE smurf:: DESTINATION ${SMURF_CMAKE_DIR})
if(SMURF_HAVE_GDCM)
  set(SMURF_HAVE_GDCM_CONFIG TRUE)
else()
  set(SMURF_HAVE_GDCM_CONFIG FALSE)
endif()
configure_package_config_file(cmake/smurfConfig.cmake.in
  "${PROJECT_BINARY_DIR}/smurfConfig.cmake" INSTALL_DESTINATION ${SMURF_CMAKE_DIR})
write_basic_package_version_file("${PROJECT_BINARY_DIR}/smurfConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/smurfConfig.cmake" "${PROJECT_BINARY_DIR}/smurfConfigVersion.cmake"
        DESTINATION ${SMURF_CMAKE_DIR})
