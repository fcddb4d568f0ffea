# One GoogleTest executable per tests/test_*.cpp, each test registered with CTest.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB SHELLSOUND_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# Every test starts MPI once, as main does (ZMUMPS needs it).
add_library(shellsound_test_main STATIC gtest_mpi_main.cpp)
target_link_libraries(shellsound_test_main PUBLIC shellsound_common GTest::gtest)
foreach(src ${SHELLSOUND_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE shellsound_cli shellsound_test_main)
  target_include_directories(${name} SYSTEM PRIVATE ${SPECTRA_INCLUDE_DIR})
  target_compile_definitions(${name} PRIVATE
    SHELLSOUND_BINARY="$<TARGET_FILE:shellsound>" SHELLSOUND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} shellsound)
  # The thin spheres' checks take 5-7 min alone and were seen at 15 min on a machine running
  # other solves beside the suite; the limit is for hangs, not for speed.
  set(timeout 900)
  if(name STREQUAL "test_shell_modes")
    set(timeout 2400)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${timeout})
endforeach()
