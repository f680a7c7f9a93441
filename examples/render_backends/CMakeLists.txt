# Example: render one scene on every backend of an installed octrace and compare the images.
# A standalone project: cmake -S . -B build -DCMAKE_PREFIX_PATH=<octrace prefix>
cmake_minimum_required(VERSION 3.20)
project(octrace_render_backends LANGUAGES CXX)
find_package(octrace CONFIG REQUIRED)
add_executable(render_backends render_backends.cpp)
target_link_libraries(render_backends PRIVATE octrace::octrace)
