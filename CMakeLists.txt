cmake_minimum_required(VERSION 3.0.2)
project(lfd_actions)

find_package(catkin REQUIRED COMPONENTS
  actionlib_msgs
  geometry_msgs
  message_generation
  sensor_msgs
  std_msgs
  std_srvs
)

catkin_python_setup()

add_message_files(FILES
  ClassificationResult.msg
  ClassifiedSegment.msg
  Demonstration.msg
  DemonstrationSample.msg
  LiveRecognition.msg
  PrimitiveOutcome.msg
  SceneObjects.msg
  TaskStep.msg
)

add_service_files(FILES
  ClassifyAction.srv
  ConfirmAction.srv
  SaveDemonstration.srv
  StampedHome.srv
)

add_action_files(FILES
  PerformAction.action
  PerformTask.action
)

generate_messages(DEPENDENCIES actionlib_msgs geometry_msgs sensor_msgs std_msgs)

catkin_package(CATKIN_DEPENDS actionlib_msgs geometry_msgs message_runtime sensor_msgs std_msgs std_srvs)

# Development tools of the checkout, not programs of the package:
#catkin_lint: ignore uninstalled_script[script=env.sh]
#catkin_lint: ignore uninstalled_script[script~tools/.*]
#catkin_lint: ignore uninstalled_script[script~test/.*]
catkin_install_python(PROGRAMS
  scripts/classify_action
  scripts/command_guard
  scripts/demo_report
  scripts/demonstrate
  scripts/export_bag
  scripts/export_dataset
  scripts/joy_node
  scripts/lab_check
  scripts/learn_task
  scripts/mico_sim
  scripts/pad
  scripts/recognize_live
  scripts/perform
  scripts/perform_action
  scripts/record_demonstration
  scripts/scripted_operator
  scripts/study_plan
  scripts/study_report
  scripts/study_trial
  scripts/xbox_teleop
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)

install(PROGRAMS scripts/capture_all.sh
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)

install(DIRECTORY config data launch urdf
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}
)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  find_package(roslaunch REQUIRED)

  # The pure core's tests run under pytest with the interpreter catkin was
  # configured with (the project's venv), writing JUnit XML where
  # catkin_test_results looks for it.
  catkin_run_tests_target(pytest unit pytest-unit.xml
    COMMAND "${PYTHON_EXECUTABLE} -m pytest -q ${PROJECT_SOURCE_DIR}/test/unit --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-unit.xml"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

  file(GLOB launch_files ${PROJECT_SOURCE_DIR}/launch/*.launch)
  foreach(launch_file ${launch_files})
    roslaunch_add_file_check(${launch_file})
  endforeach()

  # The longest rostests (measured: 20 to 90 s each) are registered first, so
  # that run side by side (catkin_make -jN) they start first and the run does
  # not end waiting on one of them; the rest follow in name order.
  set(long_rostests task perform_task recognize_live_jaco recognize_live_kinova mico_sim_kinova perform
    mico_sim_jaco teleop_sim_buttons record_kill command_guard study_trial demonstrate)
  set(rostest_files)
  foreach(name ${long_rostests})
    list(APPEND rostest_files ${PROJECT_SOURCE_DIR}/test/ros/${name}.test)
  endforeach()
  file(GLOB other_rostests ${PROJECT_SOURCE_DIR}/test/ros/*.test)
  list(REMOVE_ITEM other_rostests ${rostest_files})
  list(APPEND rostest_files ${other_rostests})
  foreach(rostest_file ${rostest_files})
    add_rostest(${rostest_file})
  endforeach()
endif()
