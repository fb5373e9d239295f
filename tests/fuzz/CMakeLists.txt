# libFuzzer targets (clang: -fsanitize=fuzzer), built with PEDTRACK_BUILD_FUZZERS=ON and normally
# with PEDTRACK_SANITIZE=ON (ASan + UBSan). scripts/test.sh runs each for a bounded time from the
# checked-in seed corpus corpus/<target>/ (see tests/fuzz/README.md).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PEDTRACK_BUILD_FUZZERS needs clang (libFuzzer): configure with "
    "-DCMAKE_CXX_COMPILER=clang++ (Debian: apt-get install clang)")
endif()
foreach(_target detections seqinfo config tracker_step checkpoint)
  add_executable(fuzz_${_target} fuzz_${_target}.cpp)
  target_include_directories(fuzz_${_target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_${_target} PRIVATE pedtrack::pedtrack pedtrack_warnings
    pedtrack_sanitizers)
  target_compile_options(fuzz_${_target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${_target} PRIVATE -fsanitize=fuzzer)
endforeach()
