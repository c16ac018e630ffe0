# hilnet::run: what a run is (the scenario schema and its reader, the run
# configuration both processes read), which transport each side gets, and the
# in-process loop. Above plant_server and controller_client, below the CLI.
add_library(hilnet_run STATIC scenario.cc plant_registry.cc endpoints.cc inprocess_run.cc run_config.cc)
add_library(hilnet::run ALIAS hilnet_run)
target_include_directories(hilnet_run PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(hilnet_run PUBLIC hilnet::plant hilnet::controller hilnet::transport hilnet::socketcan hilnet::common
                                 PRIVATE OpenSSL::Crypto)
target_compile_definitions(hilnet_run PRIVATE HILNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_features(hilnet_run PUBLIC cxx_std_20)
target_compile_options(hilnet_run PRIVATE -Wall -Wextra)
