# Project-wide pieces every stage uses: errors that name the fix, logging, HDF5 I/O, atomic files, MPI.
add_library(shellsound_common error.cpp log.cpp h5.cpp atomic_file.cpp mpi_session.cpp)
target_include_directories(shellsound_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shellsound_common PUBLIC Eigen3::Eigen spdlog::spdlog PkgConfig::HDF5_OMPI MPI::MPI_C)
target_compile_definitions(shellsound_common PUBLIC SHELLSOUND_VERSION="${PROJECT_VERSION}")
# Only MPI's C interface is used: without this, Open MPI's mpi.h pulls in its C++ bindings, which
# need libmpi_cxx (deal.II links it, but tests of the lower stages do not link deal.II).
target_compile_definitions(shellsound_common PRIVATE OMPI_SKIP_MPICXX=1)
