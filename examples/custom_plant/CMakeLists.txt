# A plant plugin built against an installed hilnet:
#   ./hilnet install --prefix P
#   cmake -S examples/custom_plant -B examples/custom_plant/build -DCMAKE_PREFIX_PATH=P
#   cmake --build examples/custom_plant/build
cmake_minimum_required(VERSION 3.25)
project(voice_coil LANGUAGES CXX)

find_package(hilnet 0.1 REQUIRED)

add_library(voice_coil MODULE voice_coil.cc)
target_link_libraries(voice_coil PRIVATE hilnet::plant_plugin)
