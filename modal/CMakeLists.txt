# modal/: thin-shell energies, materials, the generalized eigen-solve, the modal-model file.
file(GLOB SHELLSOUND_MODAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(shellsound_modal ${SHELLSOUND_MODAL_SOURCES})
target_include_directories(shellsound_modal SYSTEM PUBLIC ${SPECTRA_INCLUDE_DIR})
target_link_libraries(shellsound_modal PUBLIC shellsound_meshes shellsound_common nlohmann_json::nlohmann_json
                      PRIVATE shellsound_cholmod)
