add_library(hilnet_sensors STATIC
  quantizer.cc
  capacitance_probe.cc)
add_library(hilnet::sensors ALIAS hilnet_sensors)
target_include_directories(hilnet_sensors PUBLIC "${PROJECT_SOURCE_DIR}")
target_compile_features(hilnet_sensors PUBLIC cxx_std_20)
target_compile_options(hilnet_sensors PRIVATE -Wall -Wextra)
