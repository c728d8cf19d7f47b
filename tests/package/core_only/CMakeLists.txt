# An outside project that takes only the core component: analytic surfaces need neither
# Embree nor OpenImageIO, and a static install must not ask for them either.
cmake_minimum_required(VERSION 3.20)
project(smurf_core_only LANGUAGES CXX)
find_package(smurf 0.1 CONFIG REQUIRED COMPONENTS core)
if(TARGET embree OR TARGET PkgConfig::OIIO)
  message(FATAL_ERROR "find_package(smurf COMPONENTS core) looked for Embree or OpenImageIO")
endif()
add_executable(core_only main.cpp)
target_link_libraries(core_only PRIVATE smurf::core)
