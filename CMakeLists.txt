cmake_minimum_required(VERSION 3.20)

# The one place the version is written: Python's __version__ and pedtrack/version.hpp read it.
project(pedtrack VERSION 0.1.0 LANGUAGES CXX)

# Master-project detection (as fmtlib does): options default on only when pedtrack is the top
# project, so add_subdirectory(pedtrack) in another tree builds just the library target.
set(PEDTRACK_MASTER_PROJECT OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(PEDTRACK_MASTER_PROJECT ON)
endif()

set(_pedtrack_default_tests ${PEDTRACK_MASTER_PROJECT})
# scikit-build-core sets SKBUILD to 2, which option() does not read as true: use ON/OFF.
set(_pedtrack_skbuild OFF)
if(SKBUILD)
  set(_pedtrack_default_tests OFF)
  set(_pedtrack_skbuild ON)
endif()

option(PEDTRACK_INSTALL "Generate the install target and CMake package" ${PEDTRACK_MASTER_PROJECT})
option(PEDTRACK_BUILD_TESTS "Build the GoogleTest suite and consumer tests" ${_pedtrack_default_tests})
option(PEDTRACK_BUILD_APPS "Build the standalone executables" ${PEDTRACK_MASTER_PROJECT})
option(PEDTRACK_BUILD_PYTHON "Build the pybind11 module pedtrack_cpp._core" ${_pedtrack_skbuild})
option(PEDTRACK_PYTHON_INPLACE "Write _core next to python/pedtrack_cpp (development)" OFF)
option(PEDTRACK_BUILD_BENCHMARKS "Build the C++ benchmarks (needs libbenchmark-dev)" OFF)
option(PEDTRACK_SANITIZE
  "Build the tests, executables and fuzzers with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(PEDTRACK_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)

include(GNUInstallDirs)

find_package(Eigen3 3.3 NO_MODULE QUIET)
if(NOT TARGET Eigen3::Eigen)
  message(FATAL_ERROR
    "pedtrack needs Eigen 3.3 or newer and could not find it. On Debian/Ubuntu install it with\n"
    "  sudo apt-get install libeigen3-dev\n"
    "or point CMake at another copy with -DEigen3_DIR=<prefix>/share/eigen3/cmake.")
endif()

configure_file(cmake/version.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/generated/include/pedtrack/version.hpp @ONLY)

# ---- The header-focused library -------------------------------------------------------------
add_library(pedtrack INTERFACE)
add_library(pedtrack::pedtrack ALIAS pedtrack)
target_compile_features(pedtrack INTERFACE cxx_std_17)
target_include_directories(pedtrack INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(pedtrack INTERFACE Eigen3::Eigen)

# Warnings for the project's own targets only (never global flags).
add_library(pedtrack_warnings INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(pedtrack_warnings INTERFACE -Wall -Wextra -Werror)
endif()

# Sanitizers for the project's own executables (tests, apps, fuzzers) when PEDTRACK_SANITIZE is
# on: ASan + UBSan, every report fatal (-fno-sanitize-recover=all), -O1 to keep the compile time
# down. PEDTRACK_SANITIZED tells tests that read memory figures (the flat-memory soak in
# tests/cpp/test_tracker.cpp) that freed blocks sit in ASan's quarantine.
add_library(pedtrack_sanitizers INTERFACE)
if(PEDTRACK_SANITIZE)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    message(FATAL_ERROR "PEDTRACK_SANITIZE needs gcc or clang")
  endif()
  target_compile_options(pedtrack_sanitizers INTERFACE -fsanitize=address,undefined
    -fno-sanitize-recover=all -fno-omit-frame-pointer -O1)
  target_link_options(pedtrack_sanitizers INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(pedtrack_sanitizers INTERFACE PEDTRACK_SANITIZED=1)
endif()

# ---- Executables ------------------------------------------------------------------------------
if(PEDTRACK_BUILD_APPS OR SKBUILD)
  # The executables parse their command lines with CLI11 (Debian/Ubuntu: libcli11-dev); without
  # it they are skipped, and the library and the Python module still build.
  find_package(CLI11 2.0 CONFIG QUIET)
  if(NOT TARGET CLI11::CLI11)
    message(STATUS
      "pedtrack: CLI11 not found, skipping the executables (pedtrack-mot). Install it with\n"
      "  sudo apt-get install libcli11-dev\n"
      "or point CMake at it with -DCLI11_DIR=<prefix>/share/cmake/CLI11.")
  else()
    file(GLOB _pedtrack_apps CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/apps/*.cpp)
    foreach(_app_src IN LISTS _pedtrack_apps)
      # cpp/src/apps/pedtrack_mot.cpp -> target pedtrack_mot, executable pedtrack-mot
      get_filename_component(_app ${_app_src} NAME_WE)
      string(REPLACE "_" "-" _app_output ${_app})
      add_executable(${_app} ${_app_src})
      set_target_properties(${_app} PROPERTIES OUTPUT_NAME ${_app_output})
      target_link_libraries(${_app} PRIVATE pedtrack::pedtrack pedtrack_warnings
        pedtrack_sanitizers CLI11::CLI11)
      list(APPEND PEDTRACK_APP_TARGETS ${_app})
    endforeach()
  endif()
endif()

# ---- Python module ----------------------------------------------------------------------------
if(PEDTRACK_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  # One bind_<area>.cpp per group of headers, called in this order by the generated registry.
  # The order matters: pybind11 writes a signature when a function is bound, and names a
  # parameter's Python type only if that type is bound already, so an area comes after the
  # areas whose types it uses (config first: Tracker, track_sequence and config_for_sequence
  # take a TrackerConfig). A new bind_<area>.cpp must be added here; a file missing from the
  # list, or a listed area without its file, stops the configuration.
  set(PEDTRACK_BINDING_AREAS
    config        # every *Config class and enum (pedtrack/config_schema.hpp)
    appearance
    assignment
    camera_motion
    gating
    io
    jipda
    kalman
    ground_plane  # uses TrackerConfig (config_for_ground_plane)
    tracker       # uses TrackerConfig, GroundPlane (use_image_projection)
    sequence      # uses TrackerConfig, GroundPlane, FootPointNoise
    fusion)       # uses TrackerConfig, GroundPlane, FootPointNoise
  file(GLOB _pedtrack_bind_found CONFIGURE_DEPENDS
    RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/bindings
    ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/bindings/bind_*.cpp)
  set(_pedtrack_bind_sources "")
  set(_decls "")
  set(_calls "")
  foreach(_area IN LISTS PEDTRACK_BINDING_AREAS)
    list(FIND _pedtrack_bind_found bind_${_area}.cpp _index)
    if(_index EQUAL -1)
      message(FATAL_ERROR "PEDTRACK_BINDING_AREAS lists '${_area}', but there is no "
        "cpp/src/bindings/bind_${_area}.cpp")
    endif()
    list(REMOVE_AT _pedtrack_bind_found ${_index})
    list(APPEND _pedtrack_bind_sources
      ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/bindings/bind_${_area}.cpp)
    string(APPEND _decls "void bind_${_area}(pybind11::module_& m);\n")
    string(APPEND _calls "  bind_${_area}(m);\n")
  endforeach()
  if(_pedtrack_bind_found)
    message(FATAL_ERROR "cpp/src/bindings has ${_pedtrack_bind_found}, which "
      "PEDTRACK_BINDING_AREAS in CMakeLists.txt does not list: add each to the list, after the "
      "areas whose types it uses")
  endif()
  configure_file(cmake/bind_registry.cpp.in
    ${CMAKE_CURRENT_BINARY_DIR}/generated/bind_registry.cpp @ONLY)
  pybind11_add_module(_core MODULE
    ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/bindings/module.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/generated/bind_registry.cpp
    ${_pedtrack_bind_sources})
  target_include_directories(_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/bindings)
  target_link_libraries(_core PRIVATE pedtrack::pedtrack pedtrack_warnings)
  target_compile_definitions(_core PRIVATE PEDTRACK_VERSION_STRING="${PROJECT_VERSION}")
  if(PEDTRACK_PYTHON_INPLACE)
    set_target_properties(_core PROPERTIES
      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python/pedtrack_cpp)
  endif()
  install(TARGETS _core LIBRARY DESTINATION pedtrack_cpp COMPONENT python)
  if(SKBUILD AND PEDTRACK_APP_TARGETS)
    install(TARGETS ${PEDTRACK_APP_TARGETS} RUNTIME DESTINATION ${SKBUILD_SCRIPTS_DIR}
      COMPONENT python)
  endif()
endif()

# ---- Install and CMake package ---------------------------------------------------------------
if(PEDTRACK_INSTALL AND NOT SKBUILD)
  include(CMakePackageConfigHelpers)
  install(DIRECTORY cpp/include/pedtrack DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
    COMPONENT devel)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/include/pedtrack/version.hpp
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pedtrack COMPONENT devel)
  install(TARGETS pedtrack EXPORT pedtrackTargets)
  if(PEDTRACK_APP_TARGETS)
    install(TARGETS ${PEDTRACK_APP_TARGETS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
  set(PEDTRACK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/pedtrack)
  install(EXPORT pedtrackTargets NAMESPACE pedtrack:: DESTINATION ${PEDTRACK_CMAKE_DIR}
    COMPONENT devel)
  configure_package_config_file(cmake/pedtrackConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/pedtrackConfig.cmake INSTALL_DESTINATION ${PEDTRACK_CMAKE_DIR})
  # An INTERFACE library is architecture-independent: any pointer size may consume it.
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/pedtrackConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pedtrackConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/pedtrackConfigVersion.cmake
    DESTINATION ${PEDTRACK_CMAKE_DIR} COMPONENT devel)
endif()

# ---- Tests ------------------------------------------------------------------------------------
if(PEDTRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(PEDTRACK_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

if(PEDTRACK_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks/cpp)
endif()
