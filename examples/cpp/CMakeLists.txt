# A program of its own that uses an installed pose6d:
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=<the install prefix>
#   cmake --build build-example && build-example/locate_box
cmake_minimum_required(VERSION 3.20)
project(pose6d_example LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(pose6d 0.1 REQUIRED)

add_executable(locate_box locate_box.cpp)
target_link_libraries(locate_box PRIVATE pose6d::pose6d)
