# C++ benchmarks (Google Benchmark): one executable per bench_<name>.cpp.
find_package(benchmark REQUIRED)
file(GLOB _pedtrack_bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(_src IN LISTS _pedtrack_bench_sources)
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE pedtrack::pedtrack pedtrack_warnings benchmark::benchmark)
endforeach()
