# modal/: thin-shell energies, materials, the generalized eigen-solve, the modal-model file, and
# the solid FE model.
#
# Two targets, so that deal.II stays inside the sources that solve PDEs (docs/performance.md, "Build notes"), as in
# acoustics/CMakeLists.txt:
#   shellsound_modal      everything else; public headers speak Eigen and the standard library
#   shellsound_modal_fem  the *_dealii.cpp sources (solid elasticity on tetrahedra), and
#                         object_modes.cpp, which computes shells and solids alike; same rule for
#                         headers (modal/solid_modes.h, modal/object_modes.h)
file(GLOB SHELLSOUND_MODAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(SHELLSOUND_MODAL_FEM_SOURCES ${SHELLSOUND_MODAL_SOURCES})
list(FILTER SHELLSOUND_MODAL_SOURCES EXCLUDE REGEX ".*/([a-z_]*_dealii|object_modes)\\.cpp$")
list(FILTER SHELLSOUND_MODAL_FEM_SOURCES INCLUDE REGEX ".*/([a-z_]*_dealii|object_modes)\\.cpp$")

add_library(shellsound_modal ${SHELLSOUND_MODAL_SOURCES})
target_include_directories(shellsound_modal SYSTEM PUBLIC ${SPECTRA_INCLUDE_DIR})
target_link_libraries(shellsound_modal PUBLIC shellsound_meshes shellsound_common nlohmann_json::nlohmann_json
                      PRIVATE shellsound_cholmod)

# deal.II: include directories and the imported library only; its interface compile flags are
# deliberately not used (docs/performance.md, "Build notes"; acoustics/CMakeLists.txt).
add_library(shellsound_modal_fem ${SHELLSOUND_MODAL_FEM_SOURCES})
target_include_directories(shellsound_modal_fem SYSTEM PRIVATE ${DEAL_II_INCLUDE_DIRS})
target_compile_definitions(shellsound_modal_fem PRIVATE BOOST_NO_AUTO_PTR)
target_compile_options(shellsound_modal_fem PRIVATE -Wno-deprecated-declarations)
target_link_libraries(shellsound_modal_fem PUBLIC shellsound_modal shellsound_meshes shellsound_common
                      PRIVATE ${DEAL_II_TARGET_RELEASE})
