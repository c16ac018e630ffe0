# A controller plugin built against an installed hilnet:
#   ./hilnet install --prefix P
#   cmake -S examples/custom_controller -B examples/custom_controller/build -DCMAKE_PREFIX_PATH=P
#   cmake --build examples/custom_controller/build
cmake_minimum_required(VERSION 3.25)
project(bearing_pid LANGUAGES CXX)

find_package(hilnet 0.1 REQUIRED)

add_library(bearing_pid MODULE bearing_pid.cc)
target_link_libraries(bearing_pid PRIVATE hilnet::controller)
