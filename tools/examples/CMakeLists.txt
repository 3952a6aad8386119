# A program built against the installed famc package, as a user's project would be:
#   cmake -S tools/examples -B build-example -DCMAKE_PREFIX_PATH=/where/famc/is/installed
cmake_minimum_required(VERSION 3.25)
project(famc_example LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(famc 0.1 REQUIRED)

add_executable(famc_example famc_example.cc)
target_link_libraries(famc_example PRIVATE famc::famc)
