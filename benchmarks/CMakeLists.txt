# Benchmarks: ratios against a baseline run in the same process (never timed assertions in tests).
file(GLOB SHELLSOUND_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${SHELLSOUND_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE shellsound_cli shellsound_cholmod)
endforeach()
