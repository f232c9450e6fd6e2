# The `swarmsight` executable's main() and the subcommand registry. Every
# apps/<group>/ registers its subcommands with swarmsight_add_command();
# swarmsight_finalize_cli() (cmake/swarmsight.cmake) links them into one binary.
add_library(swarmsight_cli_api STATIC src/cli_registry.cpp)
target_include_directories(swarmsight_cli_api PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(swarmsight_cli_api PUBLIC CLI11::CLI11)
