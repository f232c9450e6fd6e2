# The `swarmsight` executable's main() and the subcommand registry. Every
# apps/<group>/ registers its subcommands with swarmsight_add_command();
# swarmsight_finalize_cli() (cmake/swarmsight.cmake) links them into one binary.
# swarmsight_cli_headers: the header only (run_reporting_errors), for libraries
# that hold a command's logic; the registry itself must exist once, in the binary.
add_library(swarmsight_cli_headers INTERFACE)
target_include_directories(swarmsight_cli_headers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(swarmsight_cli_headers INTERFACE CLI11::CLI11 swarmsight_common)
add_library(swarmsight_cli_api STATIC src/cli_registry.cpp)
target_link_libraries(swarmsight_cli_api PUBLIC swarmsight_cli_headers)
