# An outside project that uses the installed smurf package.
cmake_minimum_required(VERSION 3.20)
project(smurf_package_check LANGUAGES CXX)
find_package(smurf 0.1 CONFIG REQUIRED)
add_executable(package_check main.cpp)
target_link_libraries(package_check PRIVATE smurf::smurf)
