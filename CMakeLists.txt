cmake_minimum_required(VERSION 3.25)
project(talkhead VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# The static libraries also link into the Python module (a shared object).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-Wall -Wextra)

option(TALKHEAD_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(TALKHEAD_FUZZ "Also build the libFuzzer harnesses (clang; implies TALKHEAD_SANITIZE)" OFF)
if(TALKHEAD_FUZZ)
  # Coverage instrumentation only: the tests keep their own main(), the harnesses link libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link)
  set(TALKHEAD_SANITIZE ON)
endif()
if(TALKHEAD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

option(TALKHEAD_NATIVE "Optimise for this machine's instruction set (-march=native)" ON)
if(TALKHEAD_NATIVE)
  add_compile_options(-march=native)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12's own AVX/AVX-512 intrinsic headers trip -W(maybe-)uninitialized (GCC bug 105593)
    add_compile_options(-Wno-maybe-uninitialized -Wno-uninitialized)
  endif()
endif()

find_package(PkgConfig REQUIRED)
# OpenBLAS: LAPACK's Cholesky and inverse-from-factor for the GP core, and Eigen's large
# products routed to it (EIGEN_USE_BLAS), multi-threaded.
find_library(OPENBLAS_LIBRARY NAMES openblas REQUIRED)
add_compile_definitions(EIGEN_USE_BLAS)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswresample libswscale)
pkg_check_modules(SPHINX REQUIRED pocketsphinx sphinxbase)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
pkg_check_modules(RUBBERBAND REQUIRED IMPORTED_TARGET rubberband)
# Debian's .pc files name include directories that do not exist; keep the ones that do.
set(SPHINX_INCLUDES "")
foreach(dir ${SPHINX_INCLUDE_DIRS})
  if(EXISTS ${dir})
    list(APPEND SPHINX_INCLUDES ${dir})
  endif()
endforeach()
add_library(sphinx INTERFACE)
target_include_directories(sphinx SYSTEM INTERFACE ${SPHINX_INCLUDES})
target_link_libraries(sphinx INTERFACE ${SPHINX_LIBRARIES})

add_compile_definitions(TALKHEAD_VERSION="${PROJECT_VERSION}")

# One static library per module; dependencies flow one way:
# cli, python, serve -> pipeline -> (eval, model, render, cues) -> methods -> (gp, nn, frontend, vlmm)
#   -> (audio, phonetics, face, metrics) -> corpus -> media -> core
# Installed, the modules' headers live under include/talkhead/ and the public header
# include/talkhead/talkhead.hpp includes the front door's.
set(TALKHEAD_MODULES "")
function(talkhead_module name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  add_library(th_${name} STATIC ${srcs})
  target_include_directories(th_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
                                               $<INSTALL_INTERFACE:include/talkhead>)
  target_link_libraries(th_${name} PUBLIC ${ARGN})
  set(TALKHEAD_MODULES ${TALKHEAD_MODULES} th_${name} PARENT_SCOPE)
endfunction()

talkhead_module(core spdlog::spdlog fmt::fmt OpenMP::OpenMP_CXX Eigen3::Eigen ${OPENBLAS_LIBRARY} PkgConfig::XXHASH)
# What a program built against the library must compile with too: the same Eigen (routed to
# BLAS, vectorised for this machine) and C++20.
target_compile_definitions(th_core PUBLIC EIGEN_USE_BLAS)
target_compile_features(th_core PUBLIC cxx_std_20)
if(TALKHEAD_NATIVE)
  target_compile_options(th_core PUBLIC -march=native)
endif()
# FFmpeg is opened on first use (media/ffmpeg_library.hpp), not linked: its headers only.
talkhead_module(media th_core ${CMAKE_DL_LIBS})
target_include_directories(th_media SYSTEM PUBLIC ${FFMPEG_INCLUDE_DIRS})
talkhead_module(corpus th_media)
talkhead_module(audio th_media sphinx Eigen3::Eigen PkgConfig::RUBBERBAND)
talkhead_module(phonetics th_corpus sphinx Eigen3::Eigen)
talkhead_module(metrics th_core Eigen3::Eigen)
talkhead_module(frontend th_audio th_phonetics th_face)
talkhead_module(methods th_audio th_phonetics th_metrics th_gp th_nn)
talkhead_module(model th_frontend th_methods th_vlmm th_gp)
talkhead_module(eval th_model th_metrics)
talkhead_module(vlmm th_core nlohmann_json::nlohmann_json)
find_package(dlib REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
talkhead_module(face th_media Eigen3::Eigen dlib::dlib opencv_core opencv_imgproc)
talkhead_module(render th_face)
talkhead_module(gp th_core Eigen3::Eigen dlib::dlib)
talkhead_module(nn th_core Eigen3::Eigen dlib::dlib)
talkhead_module(cues th_phonetics fmt::fmt nlohmann_json::nlohmann_json)
talkhead_module(pipeline th_eval th_model th_render th_cues)

# The library as one target: the front door and the public header.
add_library(talkhead_library INTERFACE)
add_library(talkhead::talkhead ALIAS talkhead_library)
set_target_properties(talkhead_library PROPERTIES EXPORT_NAME talkhead)
target_include_directories(talkhead_library INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                      $<INSTALL_INTERFACE:include>)
target_link_libraries(talkhead_library INTERFACE th_pipeline)

# The service, a client of the front door: Boost.Beast/Asio (header-only) and Boost.URL
# (compiled into th_serve).
find_package(Boost 1.81 REQUIRED)
find_package(Threads REQUIRED)
talkhead_module(serve talkhead_library Boost::headers Threads::Threads)
target_compile_definitions(th_serve PUBLIC BOOST_URL_NO_LIB)

include(GNUInstallDirs)
file(GLOB cli_srcs CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(talkhead ${cli_srcs})
# The demo's corpus, relative to the binary's folder's parent (the install prefix).
target_compile_definitions(talkhead PRIVATE TALKHEAD_DATADIR="${CMAKE_INSTALL_DATADIR}")
target_link_libraries(talkhead PRIVATE talkhead::talkhead th_serve th_corpus th_vlmm th_audio th_phonetics th_model th_render th_gp CLI11::CLI11 nlohmann_json::nlohmann_json)

# The embedded corpus where the demo finds it: BINDIR/../share/talkhead/ (a link in the build tree).
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/talkhead)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/data/grid-s1-mini ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/talkhead/grid-s1-mini
     SYMBOLIC)
# The service's web page, found the same way: BINDIR/../share/talkhead/web.
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/web ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/talkhead/web SYMBOLIC)

# The Python module, for Debian's /usr/bin/python3 (an ASan build could not be imported by it).
option(TALKHEAD_PYTHON "Build the Python module into build/python/" ON)
if(TALKHEAD_PYTHON AND NOT TALKHEAD_SANITIZE)
  if(EXISTS /usr/bin/python3 AND NOT Python_EXECUTABLE)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python COMPONENTS Interpreter Development REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  # A package: the compiled module (talkhead._talkhead) and its Python parts (talkhead.distributed).
  pybind11_add_module(talkhead_python src/python/module.cpp)
  set_target_properties(talkhead_python PROPERTIES OUTPUT_NAME _talkhead LIBRARY_OUTPUT_DIRECTORY
                                                   ${CMAKE_BINARY_DIR}/python/talkhead)
  target_link_libraries(talkhead_python PRIVATE talkhead::talkhead)
  file(GLOB talkhead_python_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/python/talkhead/*.py)
  foreach(source ${talkhead_python_sources})
    get_filename_component(name ${source} NAME)
    configure_file(${source} ${CMAKE_BINARY_DIR}/python/talkhead/${name} COPYONLY)
  endforeach()
endif()

# cmake --install: the binary, the libraries with a CMake package (find_package(talkhead)),
# the headers under include/talkhead/, and the embedded corpus (with its attribution).
include(CMakePackageConfigHelpers)
install(TARGETS talkhead RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${TALKHEAD_MODULES} sphinx talkhead_library EXPORT talkheadTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/talkhead DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY src/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/talkhead FILES_MATCHING PATTERN "*.hpp"
        PATTERN "cli" EXCLUDE PATTERN "python" EXCLUDE)
install(DIRECTORY data/grid-s1-mini DESTINATION ${CMAKE_INSTALL_DATADIR}/talkhead)
install(DIRECTORY web DESTINATION ${CMAKE_INSTALL_DATADIR}/talkhead)
install(EXPORT talkheadTargets NAMESPACE talkhead:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/talkhead)
configure_package_config_file(cmake/talkheadConfig.cmake.in ${CMAKE_BINARY_DIR}/talkheadConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/talkhead)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/talkheadConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/talkheadConfig.cmake ${CMAKE_BINARY_DIR}/talkheadConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/talkhead)

enable_testing()
add_subdirectory(tests)
if(TALKHEAD_FUZZ)
  add_subdirectory(fuzz)
endif()

option(TALKHEAD_BENCH "Build the benchmarks" ON)
if(TALKHEAD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
# The slow CLI tests run two of bench's tools (lip_report, make_takes); a build without bench
# (the sanitized one runs the quick tests only) has neither.
if(TARGET test_cli_slow AND TARGET lip_report AND TARGET make_takes)
  add_dependencies(test_cli_slow lip_report make_takes)
endif()
# bench/tts-voices end to end, on the slow tests' trained model (tests/support/train-test-model).
if(TARGET lip_report AND TARGET speech_inputs)
  add_test(NAME bench.tts_voices_run COMMAND /usr/bin/python3 -m unittest -v test_tts_voices_run
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/tests/bench)
  set_tests_properties(bench.tts_voices_run PROPERTIES LABELS cli-slow TIMEOUT 600 FIXTURES_REQUIRED trained_model
    ENVIRONMENT "TALKHEAD_BIN=$<TARGET_FILE:talkhead>;TALKHEAD_TRAINED_MODEL=${CMAKE_BINARY_DIR}/trained-test-model;TALKHEAD_MINI=${PROJECT_SOURCE_DIR}/data/grid-s1-mini")
endif()
