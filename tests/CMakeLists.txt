find_package(GTest REQUIRED)
# Tests find the embedded corpus and the shared one through the source tree.
add_compile_definitions(TALKHEAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
include(GoogleTest)

# One test executable per module, labelled with the module's name (ctest -L gp). Tests that
# train models or read the whole shared corpus live in *_slow_test.cpp files and go into a
# second executable labelled `MODULE-slow` (ctest matches labels as regular expressions, so
# `ctest -L cli` still selects them and `ctest -LE slow` is the quick loop).
function(talkhead_test_exe name label sources)
  add_executable(${name} ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/test_main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/test_paths.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli_runner.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE TALKHEAD_BIN="$<TARGET_FILE:talkhead>"
                                             TALKHEAD_PYTHON_DIR="${CMAKE_BINARY_DIR}/python")
  add_dependencies(${name} talkhead)
  # Every test has a timeout, so a hang fails instead of stalling CI: generous for the sanitizer
  # build (several times slower), larger for the slow ones.
  if(label MATCHES "slow")
    set(timeout 1800)
  else()
    set(timeout 600)
  endif()
  # ${name}_properties: more test properties of one executable (a fixture it needs).
  gtest_discover_tests(${name} PROPERTIES LABELS "${label}" TIMEOUT ${timeout} ${${name}_properties}
                       DISCOVERY_TIMEOUT 60)
endfunction()

function(talkhead_test module)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  file(GLOB slow CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_slow_test.cpp)
  if(slow)
    list(REMOVE_ITEM srcs ${slow})
    talkhead_test_exe(test_${module}_slow "${module}-slow" "${slow}" ${ARGN})
  endif()
  talkhead_test_exe(test_${module} "${module}" "${srcs}" ${ARGN})
endfunction()

# Media with chosen defects (support/crafted_media.hpp), for the media and CLI tests.
add_library(test_crafted_media STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/crafted_media.cpp)
target_include_directories(test_crafted_media PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_crafted_media PUBLIC th_media)

talkhead_test(core th_core)
talkhead_test(media th_media test_crafted_media)
talkhead_test(corpus th_corpus)
talkhead_test(audio th_audio th_corpus)
talkhead_test(vlmm th_vlmm th_corpus)
talkhead_test(phonetics th_phonetics th_audio)  # th_audio: re-voiced speech (shift_voice) to align
talkhead_test(face th_face)
talkhead_test(gp th_gp)
talkhead_test(nn th_nn)
talkhead_test(metrics th_metrics)
talkhead_test(frontend th_frontend)
talkhead_test(methods th_methods)
talkhead_test(model th_model th_eval)
# The pipeline tests share one small model, trained once per CTest run by this fixture.
add_executable(write_small_model ${CMAKE_CURRENT_SOURCE_DIR}/support/write_small_model.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/test_paths.cpp)
target_link_libraries(write_small_model PRIVATE th_pipeline GTest::gtest)
target_include_directories(write_small_model PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set(small_model ${CMAKE_BINARY_DIR}/pipeline-test/small.thm)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/pipeline-test)
add_test(NAME pipeline.small_model COMMAND write_small_model ${small_model})
set_tests_properties(pipeline.small_model PROPERTIES FIXTURES_SETUP pipeline_model LABELS pipeline TIMEOUT 900)
set(test_pipeline_properties FIXTURES_REQUIRED pipeline_model ENVIRONMENT TALKHEAD_SMALL_MODEL=${small_model})
set(test_pipeline_slow_properties ${test_pipeline_properties})
talkhead_test(pipeline th_pipeline)
talkhead_test(render th_render)
talkhead_test(cues th_cues)
# The slow CLI tests and the service's share one model trained through the binary once per
# CTest run (tests/support/train-test-model).
set(trained_model ${CMAKE_BINARY_DIR}/trained-test-model)
add_test(NAME trained_test_model COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/train-test-model
         $<TARGET_FILE:talkhead> ${PROJECT_SOURCE_DIR}/data/grid-s1-mini ${trained_model})
set_tests_properties(trained_test_model PROPERTIES FIXTURES_SETUP trained_model LABELS "cli-slow;serve-slow"
                     TIMEOUT 900)
set(test_cli_slow_properties FIXTURES_REQUIRED trained_model ENVIRONMENT TALKHEAD_TRAINED_MODEL=${trained_model})
talkhead_test(cli th_media th_audio test_crafted_media)

# The service: quick tests of its parts; slow ones against a running `talkhead serve` with a
# model trained once by the trained_test_model fixture, and the web page in headless Chromium.
talkhead_test_exe(test_serve serve ${CMAKE_CURRENT_SOURCE_DIR}/serve/serve_test.cpp th_serve)
set(serve_fixture ${trained_model})
add_executable(test_serve_slow ${CMAKE_CURRENT_SOURCE_DIR}/serve/serve_slow_test.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/test_main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/test_paths.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/cli_runner.cpp)
target_link_libraries(test_serve_slow PRIVATE th_serve GTest::gtest)
target_include_directories(test_serve_slow PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_serve_slow PRIVATE TALKHEAD_BIN="$<TARGET_FILE:talkhead>")
add_dependencies(test_serve_slow talkhead)
gtest_discover_tests(test_serve_slow DISCOVERY_TIMEOUT 60 PROPERTIES LABELS serve-slow TIMEOUT 600
                     FIXTURES_REQUIRED trained_model ENVIRONMENT "TALKHEAD_SERVE_FIXTURE=${serve_fixture}")
find_program(CHROMIUM chromium)
find_program(CHROMEDRIVER chromedriver)
add_test(NAME serve.browser COMMAND /usr/bin/python3 -m unittest -v browser_test
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/serve)
set_tests_properties(serve.browser PROPERTIES LABELS serve-slow TIMEOUT 600 FIXTURES_REQUIRED trained_model
  ENVIRONMENT "TALKHEAD_BIN=$<TARGET_FILE:talkhead>;TALKHEAD_SERVE_MODEL=${serve_fixture}/m.thm;TALKHEAD_SERVE_FIXTURE=${serve_fixture};TALKHEAD_MINI=${PROJECT_SOURCE_DIR}/data/grid-s1-mini;TALKHEAD_TEST_OUT=${CMAKE_BINARY_DIR}/serve-browser")

# bench/tts-voices' warp on synthetic tracks (its whole run: the top CMakeLists.txt, beside bench).
add_test(NAME bench.tts_voices COMMAND /usr/bin/python3 -W error -m unittest -v test_tts_voices
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/bench)
set_tests_properties(bench.tts_voices PROPERTIES LABELS bench TIMEOUT 60)

# The Python module (built unless sanitized): a quick test and a slow one that trains.
if(TARGET talkhead_python)
  foreach(kind quick slow)
    add_test(NAME python.${kind} COMMAND ${Python_EXECUTABLE} -m unittest -v test_${kind}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set(label python)
    set(timeout 600)
    if(kind STREQUAL "slow")
      set(label python-slow)
      set(timeout 1800)
    endif()
    set_tests_properties(python.${kind} PROPERTIES LABELS ${label} TIMEOUT ${timeout} ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;TALKHEAD_MINI=${PROJECT_SOURCE_DIR}/data/grid-s1-mini;TALKHEAD_CACHE=${CMAKE_BINARY_DIR}/python-test-cache;TALKHEAD_BIN=$<TARGET_FILE:talkhead>")
  endforeach()
  # talkhead.distributed on loopback clusters (Debian's python3-distributed).
  add_test(NAME python.distributed COMMAND ${Python_EXECUTABLE} -m unittest -v test_distributed
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.distributed PROPERTIES LABELS python-slow TIMEOUT 900 ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;TALKHEAD_MINI=${PROJECT_SOURCE_DIR}/data/grid-s1-mini;TALKHEAD_CACHE=${CMAKE_BINARY_DIR}/distributed-test-cache;TALKHEAD_BIN=$<TARGET_FILE:talkhead>")
endif()

# The installed package: cmake --install, an external program built with find_package(talkhead).
add_test(NAME install.package COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/run-install-test ${CMAKE_BINARY_DIR}
         ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/install-test)
set_tests_properties(install.package PROPERTIES LABELS install-slow TIMEOUT 900)
