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
add_compile_options(-Wall -Wextra)

option(TALKHEAD_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
if(TALKHEAD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

option(TALKHEAD_NATIVE "Optimise for this machine's instruction set (-march=native)" ON)
if(TALKHEAD_NATIVE)
  add_compile_options(-march=native)
  # GCC 12's own AVX/AVX-512 intrinsic headers trip -Wmaybe-uninitialized (GCC bug 105593)
  add_compile_options(-Wno-maybe-uninitialized)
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

add_compile_definitions(TALKHEAD_VERSION="${PROJECT_VERSION}"
                        TALKHEAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One static library per module; dependencies flow one way:
# cli -> (gp, vlmm, audio) -> corpus -> media -> core
function(talkhead_module name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  add_library(th_${name} STATIC ${srcs})
  target_include_directories(th_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(th_${name} PUBLIC ${ARGN})
endfunction()

talkhead_module(core spdlog::spdlog fmt::fmt OpenMP::OpenMP_CXX ${OPENBLAS_LIBRARY})
talkhead_module(media th_core PkgConfig::FFMPEG)
talkhead_module(corpus th_media)
talkhead_module(audio th_media sphinx Eigen3::Eigen)
talkhead_module(vlmm th_core nlohmann_json::nlohmann_json)
find_package(dlib REQUIRED)
talkhead_module(gp th_core Eigen3::Eigen dlib::dlib)

file(GLOB cli_srcs CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(talkhead ${cli_srcs})
target_link_libraries(talkhead PRIVATE th_corpus th_vlmm th_audio th_vlmm th_gp CLI11::CLI11 nlohmann_json::nlohmann_json)

enable_testing()
add_subdirectory(tests)

option(TALKHEAD_BENCH "Build the benchmarks" ON)
if(TALKHEAD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
