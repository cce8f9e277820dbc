# A project that uses an installed relsafe through find_package: links every layer.
cmake_minimum_required(VERSION 3.25)
project(relsafe_consumer LANGUAGES CXX)
find_package(relsafe 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE relsafe::core relsafe::sim relsafe::verify relsafe::certify relsafe::proofcheck)
