# One GoogleTest executable per tests/test_*.cpp, each test registered with CTest and labelled
# `fast` or `slow` (slow: the tests listed in tests/slow_tests.cmake, each over 10 s on the 2-core
# machine); `ctest -L fast` (scripts/test.sh --fast) runs the quick ones, plain `ctest` all.
find_package(GTest REQUIRED)
include(GoogleTest)
include(${CMAKE_CURRENT_SOURCE_DIR}/slow_tests.cmake)
file(GLOB SHELLSOUND_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# Every test starts MPI once, as main does (ZMUMPS needs it).
add_library(shellsound_test_main STATIC gtest_mpi_main.cpp)
target_link_libraries(shellsound_test_main PUBLIC shellsound_common GTest::gtest)

# The library that holds what a header declares: a test links the libraries of the headers it
# (and the tests/*.h it includes) names, and nothing else.
function(shellsound_library_of header out)
  if(header MATCHES "^cli/")
    set(lib shellsound_cli)
  elseif(header MATCHES "^validation/")
    set(lib shellsound_validation)
  elseif(header MATCHES "^synthesis/")
    set(lib shellsound_synthesis)
  elseif(header MATCHES "^acoustics/(transfer|helmholtz_pml|complex_symmetric_solver)\\.h$")
    set(lib shellsound_acoustics_fem)
  elseif(header MATCHES "^acoustics/")
    set(lib shellsound_acoustics)
  elseif(header MATCHES "^modal/(solid_modes|object_modes)\\.h$")
    set(lib shellsound_modal_fem)
  elseif(header MATCHES "^modal/")
    set(lib shellsound_modal)
  elseif(header MATCHES "^meshes/")
    set(lib shellsound_meshes)
  elseif(header MATCHES "^common/")
    set(lib shellsound_common)
  else()
    set(lib "")
  endif()
  set(${out} ${lib} PARENT_SCOPE)
endfunction()

function(shellsound_test_libraries src out)
  file(STRINGS ${src} lines REGEX "^#include \"[a-z_]+/[a-z_0-9/]+\\.h\"")
  set(libs "")
  foreach(line ${lines})
    string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" header "${line}")
    if(header MATCHES "^tests/")
      file(STRINGS ${PROJECT_SOURCE_DIR}/${header} inner REGEX "^#include \"[a-z_]+/[a-z_0-9/]+\\.h\"")
      foreach(inner_line ${inner})
        string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" inner_header "${inner_line}")
        shellsound_library_of(${inner_header} lib)
        list(APPEND libs ${lib})
      endforeach()
    else()
      shellsound_library_of(${header} lib)
      list(APPEND libs ${lib})
    endif()
  endforeach()
  list(REMOVE_DUPLICATES libs)
  set(${out} ${libs} PARENT_SCOPE)
endfunction()

foreach(src ${SHELLSOUND_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  shellsound_test_libraries(${src} libs)
  target_link_libraries(${name} PRIVATE ${libs} shellsound_test_main)
  target_include_directories(${name} SYSTEM PRIVATE ${SPECTRA_INCLUDE_DIR})
  target_compile_definitions(${name} PRIVATE
    SHELLSOUND_BINARY="$<TARGET_FILE:shellsound>" SHELLSOUND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Tests that run the command line need it built.
  file(STRINGS ${src} runs_binary REGEX "SHELLSOUND_BINARY")
  if(runs_binary)
    add_dependencies(${name} shellsound)
  endif()
  # The thin spheres' checks take 5-7 min alone and were seen at 15 min on a machine running
  # other solves beside the suite; the limit is for hangs, not for speed.
  set(timeout 900)
  if(name STREQUAL "test_shell_modes")
    set(timeout 2400)
  endif()
  if(DEFINED SHELLSOUND_SLOW_${name})
    list(JOIN SHELLSOUND_SLOW_${name} ":" slow)
    gtest_discover_tests(${name} TEST_FILTER "-${slow}" DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT ${timeout} LABELS fast)
    # COST: a fresh tree (no CTest timing data yet) starts the slow tests first, so that the
    # longest do not run alone at the end of `ctest -j2`.
    gtest_discover_tests(${name} TEST_FILTER "${slow}" DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT ${timeout} LABELS slow COST 100)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${timeout} LABELS fast)
  endif()
endforeach()

# Checks on the repository itself (Debian's python3 and python3-jsonschema, scripts/setup.sh).
# Debian's python3, to which scripts/setup.sh adds python3-jsonschema (not another python3 that
# may come first on PATH).
find_program(SHELLSOUND_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SHELLSOUND_PYTHON3)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  set(SHELLSOUND_PYTHON3 ${Python3_EXECUTABLE})
endif()
# No include from a lower folder into a higher one (common -> meshes -> modal -> acoustics ->
# synthesis -> validation -> cli).
add_test(NAME Layout.IncludesGoOneWay
         COMMAND ${SHELLSOUND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_include_layers.py ${PROJECT_SOURCE_DIR})
# Every example scene in docs/examples against docs/scene.schema.json (and broken ones refused).
add_test(NAME SceneSchema.ExamplesValidate
         COMMAND ${SHELLSOUND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_scene_schema.py ${PROJECT_SOURCE_DIR})
# Every citation of the documentation in the code resolves to a section of docs/ (or README.md),
# and nothing cites documents outside the repository.
add_test(NAME Docs.CitationsResolve
         COMMAND ${SHELLSOUND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_citations.py ${PROJECT_SOURCE_DIR})
set_tests_properties(Layout.IncludesGoOneWay SceneSchema.ExamplesValidate Docs.CitationsResolve
                     PROPERTIES LABELS fast TIMEOUT 60)
