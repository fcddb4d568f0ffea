# Project-wide pieces every stage uses: errors that name the fix, logging, HDF5 I/O, atomic files.
add_library(shellsound_common error.cpp log.cpp h5.cpp atomic_file.cpp)
target_include_directories(shellsound_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shellsound_common PUBLIC Eigen3::Eigen spdlog::spdlog PkgConfig::HDF5_OMPI)
target_compile_definitions(shellsound_common PUBLIC SHELLSOUND_VERSION="${PROJECT_VERSION}")
