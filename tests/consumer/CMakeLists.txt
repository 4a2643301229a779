# A downstream project: finds the *installed* skelsym package and links skelsym::skelsym.
cmake_minimum_required(VERSION 3.16)
project(skelsym_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(skelsym REQUIRED CONFIG)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE skelsym::skelsym)
