# ROS 1 integration (Debian 12's ros_comm packages; tools/setup.sh installs them): the nodelet
# msstereo/StereoNodelet, the node msstereo_node, msstereo_bag, and their tests. Everything ROS
# lives here; the core library stays free of ROS. Skipped with a notice when ROS is not found.
if(MSSTEREO_SANITIZE)
  # Not in the sanitizer build: the nodelet test loads the plugin into Debian's uninstrumented
  # nodelet manager, where an ASan-instrumented library cannot load (the ASan runtime must come
  # first), and Debian's ROS libraries are not instrumented, so ASan would check our code only.
  message(STATUS "msstereo: ros/ is not built with MSSTEREO_SANITIZE (see ros/CMakeLists.txt)")
  return()
endif()
# Debian's ROS CMake files run Python with Debian's modules (ament_package, catkin_pkg); a
# Python found first on PATH (pyenv, a virtual environment) lacks them and fails the configure.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for Debian's ROS CMake files")
endif()
find_package(roscpp QUIET)
find_package(nodelet QUIET)
find_package(cv_bridge QUIET)
find_package(rosbag QUIET)
find_package(image_geometry QUIET)
find_package(sensor_msgs QUIET)
find_package(stereo_msgs QUIET)
find_package(diagnostic_msgs QUIET)
find_package(pluginlib QUIET)
# The CMake files of nav_msgs and tf2_ros need catkin (through actionlib and genmsg), which Debian
# does not package; nav_msgs is headers only, tf2_ros one library (its own dependencies are
# recorded in it), so headers and library are looked for directly.
find_path(nav_msgs_INCLUDE_DIRS nav_msgs/OccupancyGrid.h)
find_path(tf2_ros_INCLUDE_DIRS tf2_ros/transform_broadcaster.h)
find_library(tf2_ros_LIBRARIES tf2_ros)
if(nav_msgs_INCLUDE_DIRS)
  set(nav_msgs_FOUND TRUE)
endif()
if(tf2_ros_INCLUDE_DIRS AND tf2_ros_LIBRARIES)
  set(tf2_ros_FOUND TRUE)
endif()
foreach(pkg roscpp nodelet cv_bridge rosbag image_geometry sensor_msgs stereo_msgs diagnostic_msgs
            pluginlib nav_msgs tf2_ros)
  if(NOT ${pkg}_FOUND)
    message(STATUS "msstereo: ROS package ${pkg} not found; the ROS nodelet, node and msstereo_bag "
                   "are not built (tools/setup.sh installs them)")
    return()
  endif()
endforeach()
message(STATUS "msstereo: ROS 1 found (roscpp ${roscpp_VERSION}); building ros/")

# The nodelet is a shared library that links the static core, so the core must be PIC. It is
# already: PCL's Qt dependency adds -fPIC to everything linking it (setting
# POSITION_INDEPENDENT_CODE here would only repeat the flag and miss every ccache entry); a core
# built without it fails to link msstereo_nodelet, loudly.

set(MSSTEREO_ROS_INCLUDE_DIRS ${roscpp_INCLUDE_DIRS} ${nodelet_INCLUDE_DIRS}
    ${cv_bridge_INCLUDE_DIRS} ${rosbag_INCLUDE_DIRS} ${image_geometry_INCLUDE_DIRS}
    ${sensor_msgs_INCLUDE_DIRS} ${stereo_msgs_INCLUDE_DIRS} ${diagnostic_msgs_INCLUDE_DIRS}
    ${pluginlib_INCLUDE_DIRS} ${nav_msgs_INCLUDE_DIRS} ${tf2_ros_INCLUDE_DIRS})
set(MSSTEREO_ROS_LIBRARIES ${roscpp_LIBRARIES} ${nodelet_LIBRARIES} ${cv_bridge_LIBRARIES}
    ${sensor_msgs_LIBRARIES} ${pluginlib_LIBRARIES} ${tf2_ros_LIBRARIES})

# A ROS package folder in the build tree (package.xml, plugin description, library under lib/),
# so that pluginlib finds the nodelet with ROS_PACKAGE_PATH=${MSSTEREO_ROS_PACKAGE_PATH}.
set(MSSTEREO_ROS_PACKAGE_PATH ${CMAKE_BINARY_DIR}/ros_package)
set(MSSTEREO_ROS_PACKAGE_DIR ${MSSTEREO_ROS_PACKAGE_PATH}/msstereo)
configure_file(package.xml ${MSSTEREO_ROS_PACKAGE_DIR}/package.xml COPYONLY)
configure_file(nodelet_plugins.xml ${MSSTEREO_ROS_PACKAGE_DIR}/nodelet_plugins.xml COPYONLY)

# Conversions and the nodelet class, shared by the plugin, the node and the tests.
add_library(msstereo_ros STATIC src/camera_info_calibration.cpp src/output_messages.cpp
                                src/stereo_nodelet.cpp src/traversability_messages.cpp)
set_target_properties(msstereo_ros PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(msstereo_ros PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                               ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(msstereo_ros SYSTEM PUBLIC ${MSSTEREO_ROS_INCLUDE_DIRS})
target_link_libraries(msstereo_ros PUBLIC msstereo_all msstereo_internal ${OpenCV_LIBS} yaml-cpp
                      ${MSSTEREO_ROS_LIBRARIES})

add_library(msstereo_nodelet SHARED src/nodelet_plugin.cpp)
target_link_libraries(msstereo_nodelet PRIVATE msstereo_ros)
set_target_properties(msstereo_nodelet PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${MSSTEREO_ROS_PACKAGE_DIR}/lib)

add_executable(msstereo_node src/stereo_node.cpp)
target_link_libraries(msstereo_node PRIVATE msstereo_ros)

add_executable(msstereo_bag src/bag_main.cpp src/pairs_folder.cpp)
target_link_libraries(msstereo_bag PRIVATE msstereo_ros msstereo_commands ${rosbag_LIBRARIES})
# Beside `msstereo`, whose `bag` command runs it (host/cli/main.cpp).
set_target_properties(msstereo_bag PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(MSSTEREO_BUILD_BENCH)
  # The nodelet's cost over `process` per frame (tools/ros_bench.sh runs it beside a roscore).
  add_executable(msstereo_ros_bench bench/publish_overhead_bench.cpp)
  target_link_libraries(msstereo_ros_bench PRIVATE msstereo_ros benchmark::benchmark)
  target_include_directories(msstereo_ros_bench PRIVATE ${CMAKE_SOURCE_DIR}/bench ${CMAKE_SOURCE_DIR}/host)
endif()

if(MSSTEREO_BUILD_TESTS)
  file(GLOB MSSTEREO_ROS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.cpp)
  add_executable(msstereo_ros_tests ${MSSTEREO_ROS_TEST_SOURCES})
  # pcl_io reads the node's clouds back (msstereo::cloud writes them without it).
  target_link_libraries(msstereo_ros_tests PRIVATE msstereo_ros ${rosbag_LIBRARIES}
                                                   ${image_geometry_LIBRARIES} ${PCL_LIBRARIES}
                                                   GTest::gtest GTest::gtest_main)
  target_compile_definitions(msstereo_ros_tests PRIVATE
    MSSTEREO_CLI="$<TARGET_FILE:msstereo_cli>"
    MSSTEREO_NODE="$<TARGET_FILE:msstereo_node>"
    MSSTEREO_ROS_PACKAGE_PATH="${MSSTEREO_ROS_PACKAGE_PATH}"
    MSSTEREO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(msstereo_ros_tests msstereo_cli msstereo_node msstereo_bag msstereo_nodelet)
  # Each test process starts its own roscore on a free loopback port (tests/ros_fixture.hpp).
  gtest_discover_tests(msstereo_ros_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
  add_test(NAME RosDemo COMMAND bash ${CMAKE_SOURCE_DIR}/tools/ros_demo.sh
                                ${CMAKE_CURRENT_BINARY_DIR}/ros_demo_test.bag)
  set_tests_properties(RosDemo PROPERTIES TIMEOUT 240
    ENVIRONMENT "MSSTEREO_BUILD_DIR=${CMAKE_BINARY_DIR};MSSTEREO_ROS_DEMO_WIDTH=320")
endif()
