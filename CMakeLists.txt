cmake_minimum_required(VERSION 3.25)
project(hilnet VERSION 0.1.0 LANGUAGES C CXX)  # C: the Cyclone DDS types idlc generates

# Options default on only when hilnet is the top-level project (fmt's idiom).
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(HILNET_TOP_LEVEL ON)
else()
  set(HILNET_TOP_LEVEL OFF)
endif()
option(HILNET_TESTS "Build the unit and integration tests" ${HILNET_TOP_LEVEL})
option(HILNET_BENCH "Build the benchmarks" ${HILNET_TOP_LEVEL})

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)
# Embedded CPython for type: python controllers: Debian's python3, whose -dev
# and numpy the build installs, not whatever python3 comes first on PATH.
set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python hilnet embeds")
find_package(pybind11 2.10 CONFIG REQUIRED)

# Where the orchestrator finds shipped scenarios, controller configs and DDS profiles
# when it runs from the build tree.
set(HILNET_SOURCE_DIR "${PROJECT_SOURCE_DIR}")

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(sensors)
add_subdirectory(transport)
add_subdirectory(plant_server)
add_subdirectory(controller_client)
add_subdirectory(run)
add_subdirectory(analysis)
add_subdirectory(deploy)

include(cmake/install.cmake)

if(HILNET_TESTS OR HILNET_BENCH)
  enable_testing()
  add_subdirectory(tests)
endif()
