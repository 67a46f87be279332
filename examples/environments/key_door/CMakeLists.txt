# An ltlens environment plugin, built against an installed ltlens:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/where/ltlens/is/installed
#   cmake --build build
cmake_minimum_required(VERSION 3.25)
project(key_door LANGUAGES CXX)

find_package(ltlens 0.1 CONFIG REQUIRED)
ltlens_add_environment(NAME key_door SOURCES key_door.cpp)
