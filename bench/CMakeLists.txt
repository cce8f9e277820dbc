# Google Benchmark suites: one executable per bench/<name>_bench.cpp. Figures and the commands that
# produced them are in docs/performance.md.
find_package(benchmark REQUIRED)
file(GLOB RELSAFE_BENCH_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${RELSAFE_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE relsafe::sim benchmark::benchmark benchmark::benchmark_main relsafe_source_dir)
  if(RELSAFE_BUILD_VERIFY)
    target_link_libraries(${name} PRIVATE relsafe::verify relsafe::certify)
  endif()
  relsafe_target_warnings(${name})
endforeach()
