# Example: trace rays of your own against a scene with an installed octrace.
# A standalone project: cmake -S . -B build -DCMAKE_PREFIX_PATH=<octrace prefix>
cmake_minimum_required(VERSION 3.20)
project(octrace_trace_rays LANGUAGES CXX)
find_package(octrace CONFIG REQUIRED)
add_executable(trace_rays trace_rays.cpp)
target_link_libraries(trace_rays PRIVATE octrace::octrace)
