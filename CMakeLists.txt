# shellsound: the sound of struck objects from their shape and material.
# One build; each pipeline stage is a library target, the `shellsound` CLI links them.
cmake_minimum_required(VERSION 3.25)
project(shellsound VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SHELLSOUND_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SHELLSOUND_BUILD_BENCHMARKS "Build the benchmarks" ON)

# ccache and a fast linker keep rebuilds cheap (docs/performance.md, "Build notes").
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()
find_program(LLD_PROGRAM ld.lld)
if(LLD_PROGRAM)
  add_link_options(-fuse-ld=lld)
endif()

add_compile_options(-Wall -Wextra -Wpedantic -Wno-unused-parameter)

# ---- third-party libraries (Debian 12 packages; scripts/setup.sh installs them) ----
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
# The MPI build of HDF5, the one deal.II links (never also the serial one, docs/performance.md, "Build notes").
pkg_check_modules(HDF5_OMPI REQUIRED IMPORTED_TARGET hdf5-openmpi)
# MPI: started once in main (ZMUMPS is the OpenMPI build; `mpirun` spreads transfer's modes).
find_package(MPI REQUIRED COMPONENTS C)
# SHA-256 of the modal model that derived files belong to.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# deal.II 9.4 (Debian), for the stages that solve PDEs only; see acoustics/CMakeLists.txt.
find_package(deal.II 9.4 REQUIRED HINTS /usr/share/cmake/deal.II)
include(${DEAL_II_TARGET_CONFIG})  # the imported targets deal.ii / deal.ii.g, without deal_ii_setup_target

# Spectra ships a CMake config, but only headers matter.
find_path(SPECTRA_INCLUDE_DIR Spectra/SymGEigsShiftSolver.h REQUIRED)
# CHOLMOD: no CMake config ships; headers live under suitesparse/.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(shellsound_cholmod INTERFACE)
target_include_directories(shellsound_cholmod SYSTEM INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(shellsound_cholmod INTERFACE ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
# gmsh: no CMake config either.
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY gmsh REQUIRED)
add_library(shellsound_gmsh INTERFACE)
target_include_directories(shellsound_gmsh SYSTEM INTERFACE ${GMSH_INCLUDE_DIR})
target_link_libraries(shellsound_gmsh INTERFACE ${GMSH_LIBRARY})

# ---- the pipeline stages ----
add_subdirectory(common)
add_subdirectory(meshes)
add_subdirectory(modal)
add_subdirectory(acoustics)
add_subdirectory(synthesis)
add_subdirectory(validation)
add_subdirectory(cli)

if(SHELLSOUND_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SHELLSOUND_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
