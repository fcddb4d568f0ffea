# cli/: the `shellsound` command line on top of every stage: main, one file per subcommand
# (command_*.cpp), and `info`'s artifact summaries.
file(GLOB SHELLSOUND_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER SHELLSOUND_CLI_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
add_library(shellsound_cli ${SHELLSOUND_CLI_SOURCES})
target_link_libraries(shellsound_cli PUBLIC shellsound_validation shellsound_synthesis shellsound_acoustics_fem
                      shellsound_acoustics shellsound_modal_fem shellsound_modal shellsound_meshes shellsound_common
                      CLI11::CLI11)
add_executable(shellsound main.cpp)
target_link_libraries(shellsound PRIVATE shellsound_cli)
