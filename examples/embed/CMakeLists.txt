# A host application that embeds partix through its installed package.
cmake_minimum_required(VERSION 3.20)
project(partix_embed LANGUAGES CXX)
find_package(partix 0.1 REQUIRED)
add_executable(embed main.cpp)
target_link_libraries(embed PRIVATE partix::partix)
