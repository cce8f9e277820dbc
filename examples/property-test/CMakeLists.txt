# Property tests of YOUR safety filter with relsafe's generators and checkers, against an installed relsafe:
#   cmake -S examples/property-test -B build/property-test -DCMAKE_PREFIX_PATH=<relsafe's install prefix>
#   cmake --build build/property-test && build/property-test/my_filter_properties
# (docs/claims.md, "Property-test your own filter"). Needs RapidCheck (Debian: librapidcheck-dev).
cmake_minimum_required(VERSION 3.25)
project(my_filter_properties LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(relsafe 0.1 REQUIRED)
find_package(rapidcheck REQUIRED)
add_executable(my_filter_properties my_filter_properties.cpp)
target_link_libraries(my_filter_properties PRIVATE relsafe::verify rapidcheck)
