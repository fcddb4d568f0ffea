# validation/: exact reference solutions, mode identification, and the studies `shellsound validate` runs.
file(GLOB SHELLSOUND_VALIDATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(shellsound_validation ${SHELLSOUND_VALIDATION_SOURCES})
target_link_libraries(shellsound_validation PUBLIC shellsound_synthesis shellsound_acoustics_fem shellsound_acoustics shellsound_modal shellsound_meshes shellsound_common)
# cairo draws the studies' PNG plots (error against time).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
target_link_libraries(shellsound_validation PRIVATE PkgConfig::CAIRO)
