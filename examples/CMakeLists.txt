# A program using the installed screwdem package:
#   cmake -S examples -B build-example -DCMAKE_PREFIX_PATH=<screwdem install prefix>
#   cmake --build build-example && build-example/free_fall examples/free_fall.toml
cmake_minimum_required(VERSION 3.25)
project(screwdem_example LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(screwdem 0.1 REQUIRED)

add_executable(free_fall free_fall.cpp)
target_link_libraries(free_fall PRIVATE screwdem::screwdem)
