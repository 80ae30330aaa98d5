# A program outside the msstereo tree that uses an installed msstereo the way a robot's code
# would: find_package + msstereo::core only. tools/test_consumer.sh builds it against
# `cmake --install` output and runs it on a real pair (the InstalledConsumer test).
cmake_minimum_required(VERSION 3.16)
project(msstereo_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(msstereo REQUIRED)
# Reading the image files is the consumer's business (msstereo::core has no imgcodecs).
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE msstereo::core opencv_imgcodecs)
