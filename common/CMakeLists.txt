add_library(hilnet_common STATIC
  config_node.cc
  reference.cc
  yaml_json.cc
  realtime_thread.cc
  host_canaries.cc
  thread_sched_sampler.cc
  user_code.cc
  untrusted_text.cc)
add_library(hilnet::common ALIAS hilnet_common)
target_include_directories(hilnet_common PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(hilnet_common PUBLIC nlohmann_json::nlohmann_json yaml-cpp Threads::Threads ${CMAKE_DL_LIBS})
target_compile_features(hilnet_common PUBLIC cxx_std_20)
target_compile_options(hilnet_common PRIVATE -Wall -Wextra)

# ConfigNode for controller plugins (cmake/install.cmake): position-independent,
# so a plugin's shared library can link it in.
add_library(hilnet_plugin_support STATIC config_node.cc)
set_target_properties(hilnet_plugin_support PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(hilnet_plugin_support PRIVATE "${PROJECT_SOURCE_DIR}")
target_link_libraries(hilnet_plugin_support PUBLIC nlohmann_json::nlohmann_json)
target_compile_features(hilnet_plugin_support PUBLIC cxx_std_20)
