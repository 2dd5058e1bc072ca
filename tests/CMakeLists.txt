find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per module, labelled with the module's name (ctest -L gp).
function(talkhead_test module)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  add_executable(test_${module} ${srcs} ${CMAKE_CURRENT_SOURCE_DIR}/test_main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/test_paths.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli_runner.cpp)
  target_link_libraries(test_${module} PRIVATE ${ARGN} GTest::gtest)
  target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${module} PRIVATE
    TALKHEAD_BIN="$<TARGET_FILE:talkhead>")
  add_dependencies(test_${module} talkhead)
  gtest_discover_tests(test_${module} PROPERTIES LABELS ${module} DISCOVERY_TIMEOUT 60)
endfunction()

talkhead_test(core th_core)
talkhead_test(media th_media)
talkhead_test(corpus th_corpus)
talkhead_test(audio th_audio th_corpus)
talkhead_test(vlmm th_vlmm th_corpus)
talkhead_test(phonetics th_phonetics)
talkhead_test(gp th_gp)
talkhead_test(model th_model)
talkhead_test(cli th_media)
