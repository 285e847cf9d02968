# A program that embeds the jumptrack filter, built against an installed jumptrack
# (tests/install/install_test.sh; docs/board-setup.md shows the same as the minimal example).
cmake_minimum_required(VERSION 3.22)
project(jumptrack_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(jumptrack 0.1 REQUIRED)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE jumptrack::core jumptrack::hal)
target_compile_options(consumer PRIVATE -Wall -Wextra -Wconversion -Werror)
