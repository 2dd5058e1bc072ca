# An external program built against an installed talkhead, as a user would build one:
# cmake -S tests/install -B B -DCMAKE_PREFIX_PATH=PREFIX && cmake --build B
cmake_minimum_required(VERSION 3.25)
project(talkhead_external LANGUAGES CXX)
find_package(talkhead REQUIRED)
add_executable(animate_line animate_line.cpp)
target_link_libraries(animate_line PRIVATE talkhead::talkhead)
