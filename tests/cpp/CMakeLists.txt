# GoogleTest suite: one test_<header>.cpp per header, all in one executable.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB _pedtrack_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(pedtrack_tests ${_pedtrack_test_sources})
target_include_directories(pedtrack_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pedtrack_tests PRIVATE pedtrack::pedtrack pedtrack_warnings
  pedtrack_sanitizers GTest::gtest GTest::gtest_main)
target_compile_definitions(pedtrack_tests PRIVATE
  PEDTRACK_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
# test_fuzz_regressions.cpp replays found inputs through the fuzz targets' checks (tests/fuzz).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/test_fuzz_regressions.cpp PROPERTIES
  INCLUDE_DIRECTORIES ${PROJECT_SOURCE_DIR}/tests/fuzz
  COMPILE_DEFINITIONS PEDTRACK_FUZZ_DIR="${PROJECT_SOURCE_DIR}/tests/fuzz")
gtest_discover_tests(pedtrack_tests DISCOVERY_TIMEOUT 60)

# Consumer projects: one builds against an installed prefix with find_package(pedtrack), one
# pulls the source tree in with add_subdirectory. Each is configured, built and run by ctest.
set(_consumer_prefix ${CMAKE_BINARY_DIR}/consumer-install)
add_test(NAME consumer_install
  COMMAND ${CMAKE_COMMAND} --install ${CMAKE_BINARY_DIR} --prefix ${_consumer_prefix})
set_tests_properties(consumer_install PROPERTIES FIXTURES_SETUP pedtrack_installed)

foreach(_kind find_package add_subdirectory)
  set(_src ${PROJECT_SOURCE_DIR}/tests/consumers/${_kind})
  set(_bin ${CMAKE_BINARY_DIR}/consumer-${_kind})
  add_test(NAME consumer_${_kind}_build
    COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${_src} ${_bin}
      --build-generator ${CMAKE_GENERATOR}
      --build-options -DCMAKE_PREFIX_PATH=${_consumer_prefix}
        -DPEDTRACK_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DCMAKE_BUILD_TYPE=Release
        -DEigen3_DIR=${Eigen3_DIR}
      --test-command ${_bin}/consumer)
  if(_kind STREQUAL "find_package")
    set_tests_properties(consumer_${_kind}_build PROPERTIES FIXTURES_REQUIRED pedtrack_installed)
  endif()
endforeach()
