# meshes/: generators (gmsh C++ API), importers, mesh checks.
file(GLOB SHELLSOUND_MESHES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(shellsound_meshes ${SHELLSOUND_MESHES_SOURCES})
target_link_libraries(shellsound_meshes PUBLIC shellsound_common PRIVATE shellsound_gmsh)
