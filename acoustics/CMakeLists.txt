# acoustics/: exterior Helmholtz + PML (deal.II), acoustic domain meshing (gmsh), sampling on
# shells, the FFAT fit, the FFAT file and its evaluation, analytic radiators.
#
# Two targets, so that deal.II stays inside the sources that solve PDEs (docs/performance.md, "Build notes"):
#   shellsound_acoustics      everything else; public headers speak Eigen and the standard library
#   shellsound_acoustics_fem  the *_dealii.cpp and *_zmumps.cpp sources (deal.II, ZMUMPS, MPI) and
#                             transfer*.cpp, which drive them; same rule for headers
file(GLOB SHELLSOUND_ACOUSTICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(SHELLSOUND_ACOUSTICS_FEM_SOURCES ${SHELLSOUND_ACOUSTICS_SOURCES})
list(FILTER SHELLSOUND_ACOUSTICS_SOURCES EXCLUDE REGEX ".*/(transfer[a-z_]*|[a-z_]*_dealii|[a-z_]*_zmumps)\\.cpp$")
list(FILTER SHELLSOUND_ACOUSTICS_FEM_SOURCES INCLUDE REGEX ".*/(transfer[a-z_]*|[a-z_]*_dealii|[a-z_]*_zmumps)\\.cpp$")

add_library(shellsound_acoustics ${SHELLSOUND_ACOUSTICS_SOURCES})
target_link_libraries(shellsound_acoustics PUBLIC shellsound_modal shellsound_meshes shellsound_common
                      PRIVATE shellsound_gmsh OpenSSL::Crypto)

# deal.II: include directories and the imported library only. Its interface compile flags
# (-g -O2 -funroll-all-loops ...) are deliberately not used (they doubled compile times and made
# the binary ten times larger, docs/performance.md, "Build notes").
add_library(shellsound_acoustics_fem ${SHELLSOUND_ACOUSTICS_FEM_SOURCES})
target_include_directories(shellsound_acoustics_fem SYSTEM PRIVATE ${DEAL_II_INCLUDE_DIRS})
target_compile_definitions(shellsound_acoustics_fem PRIVATE BOOST_NO_AUTO_PTR)
target_compile_options(shellsound_acoustics_fem PRIVATE -Wno-deprecated-declarations)
# METIS (libmetis-dev) orders the Helmholtz matrices for MUMPS: Debian's MUMPS has no METIS of its own.
find_library(SHELLSOUND_METIS_LIBRARY metis REQUIRED)
target_link_libraries(shellsound_acoustics_fem PUBLIC shellsound_acoustics MPI::MPI_C
                      PRIVATE ${DEAL_II_TARGET_RELEASE} ${SHELLSOUND_METIS_LIBRARY})
