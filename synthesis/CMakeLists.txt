# synthesis/: for now the `shellsound` command line (subcommands in cli_*.cpp).
file(GLOB SHELLSOUND_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER SHELLSOUND_CLI_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
add_library(shellsound_cli ${SHELLSOUND_CLI_SOURCES})
target_link_libraries(shellsound_cli PUBLIC shellsound_validation shellsound_acoustics_fem shellsound_acoustics shellsound_modal shellsound_meshes shellsound_common CLI11::CLI11)
add_executable(shellsound main.cpp)
target_link_libraries(shellsound PRIVATE shellsound_cli)
