# A consumer project: find_package(sgrt) from an installed prefix.
cmake_minimum_required(VERSION 3.18)
project(sgrt_consumer C)
find_package(sgrt REQUIRED CONFIG)
add_executable(consumer consumer.c)
target_link_libraries(consumer PRIVATE sgrt::sgrt)
