# A separate project that uses an installed molten the way another C++ project would.
cmake_minimum_required(VERSION 3.25)
project(molten_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(molten CONFIG REQUIRED)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE molten::grid)
