# synthesis/: the sound-making stage (modal oscillators, listener, audio, contact, drops, scenes, the
# planner, the report) and nonlinear/ (the reduced nonlinear model) as the library shellsound_synthesis.
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
# Bullet's CMake config is broken on Debian 12 (docs/performance.md, "Build notes"): pkg-config,
# double precision throughout.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
# nonlinear/: the reduced nonlinear shell (element kernels, remainders, cubature, modal derivatives,
# the full-order reference, the integrator), in the same library: the integrator steps the linear
# oscillators of modal_synthesis.h, and scenes use both.
file(GLOB SHELLSOUND_SYNTHESIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/nonlinear/*.cpp)
add_library(shellsound_synthesis ${SHELLSOUND_SYNTHESIS_SOURCES})
# Cache keys carry the code version (synthesis/artifact_cache.h).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/artifact_cache.cpp PROPERTIES COMPILE_DEFINITIONS SHELLSOUND_VERSION="${PROJECT_VERSION}")
# The scene pipeline computes modes (modal_fem: solids too) and maps (acoustics_fem).
target_link_libraries(shellsound_synthesis PUBLIC shellsound_acoustics_fem shellsound_acoustics shellsound_modal_fem shellsound_modal shellsound_meshes shellsound_common
                      nlohmann_json::nlohmann_json PRIVATE PkgConfig::SNDFILE PkgConfig::FFTW3 PkgConfig::LIBPNG PkgConfig::BULLET)
