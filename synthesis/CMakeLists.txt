# synthesis/: the sound-making stage (modal oscillators, reduced nonlinear forces, cubature,
# listener, audio, scenes) as the library shellsound_synthesis, and the `shellsound` command line
# (cli*.cpp: one file per group of subcommands) that links every stage.
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
# Bullet's CMake config is broken on Debian 12 (DESIGN.md): pkg-config, double precision throughout.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
file(GLOB SHELLSOUND_SYNTHESIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER SHELLSOUND_SYNTHESIS_SOURCES EXCLUDE REGEX ".*/(main|cli[^/]*|artifact_info)\\.cpp$")
add_library(shellsound_synthesis ${SHELLSOUND_SYNTHESIS_SOURCES})
# Cache keys carry the code version (synthesis/artifact_cache.h).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/artifact_cache.cpp PROPERTIES COMPILE_DEFINITIONS SHELLSOUND_VERSION="${PROJECT_VERSION}")
target_link_libraries(shellsound_synthesis PUBLIC shellsound_acoustics shellsound_modal shellsound_meshes shellsound_common
                      nlohmann_json::nlohmann_json PRIVATE PkgConfig::SNDFILE PkgConfig::FFTW3 PkgConfig::LIBPNG PkgConfig::BULLET)

file(GLOB SHELLSOUND_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/artifact_info.cpp)
add_library(shellsound_cli ${SHELLSOUND_CLI_SOURCES})
target_link_libraries(shellsound_cli PUBLIC shellsound_synthesis shellsound_validation shellsound_acoustics_fem shellsound_modal_fem shellsound_acoustics
                      shellsound_modal shellsound_meshes shellsound_common CLI11::CLI11)
add_executable(shellsound main.cpp)
target_link_libraries(shellsound PRIVATE shellsound_cli)
