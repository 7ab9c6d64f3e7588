# Another project using the installed rapidadapt package (see tests/cmake/check_package.cmake).
cmake_minimum_required(VERSION 3.18)
project(rapidadapt_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(rapidadapt 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE rapidadapt::rapidadapt)
