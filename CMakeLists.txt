cmake_minimum_required(VERSION 3.0.2)
project(coop_landing)

find_package(catkin REQUIRED COMPONENTS
  message_generation
  std_msgs
  geometry_msgs
  sensor_msgs
  nav_msgs
  visualization_msgs
  diagnostic_msgs
)

# The library lives in src/coop_landing and is importable without ROS.
catkin_python_setup()

file(GLOB COOP_MSGS CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/msg ${PROJECT_SOURCE_DIR}/msg/*.msg)
add_message_files(FILES ${COOP_MSGS})
add_service_files(FILES Land.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs sensor_msgs
               nav_msgs visualization_msgs diagnostic_msgs)

file(GLOB COOP_NODES ${PROJECT_SOURCE_DIR}/nodes/*)
catkin_install_python(PROGRAMS ${COOP_NODES} scripts/coop-landing
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# msg/ and srv/ are installed by add_message_files / add_service_files (installing them
# here too fails: "cannot duplicate symlink" in a linked package folder).
install(DIRECTORY launch config urdf rviz
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# launch/drone.launch finds it as $(find coop_landing)/scripts/control_priority
install(PROGRAMS scripts/control_priority
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/scripts)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  find_package(roslaunch REQUIRED)
  # every launch file, its required args (fcu_url, bag) unset (test_launch_files.py does too)
  roslaunch_add_file_check(launch IGNORE_UNSET_ARGS)
  # Every rostest file is registered; `catkin_make run_tests` runs them.
  file(GLOB COOP_ROSTESTS ${PROJECT_SOURCE_DIR}/test/rostest/*.test)
  foreach(T ${COOP_ROSTESTS})
    add_rostest(${T})
  endforeach()
  # pytest tiers (no ROS master): unit and in-process simulation.
  foreach(TIER unit sim)
    catkin_run_tests_target("pytest" ${TIER} "pytest-${TIER}.xml"
      COMMAND "${PYTHON_EXECUTABLE} -m pytest -q ${PROJECT_SOURCE_DIR}/test/${TIER} --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-${TIER}.xml"
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  endforeach()
endif()
