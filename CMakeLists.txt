cmake_minimum_required(VERSION 3.16)
project(rl2 LANGUAGES CXX)

# --- toolchain ----------------------------------------------------------------------
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

set(RL2_CATKIN_COMPONENTS
  roscpp rospy std_msgs geometry_msgs sensor_msgs nav_msgs visualization_msgs
  move_base_msgs actionlib actionlib_msgs nodelet pluginlib tf2 tf2_ros tf2_geometry_msgs
  laser_geometry pcl_conversions std_srvs dynamic_reconfigure map_msgs roslib)
find_package(catkin REQUIRED COMPONENTS ${RL2_CATKIN_COMPONENTS} message_generation)
find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(yaml-cpp REQUIRED)
# the Costmap nodelet's point-cloud sources: VoxelGrid downsampling (rl2/ros/observation_sources.h)
find_package(PCL REQUIRED COMPONENTS common filters)
# Python3 before pybind11 (ROS_ON_DEBIAN gotcha 3); PYTHON_EXECUTABLE = the workspace venv.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
find_package(pybind11 REQUIRED)

catkin_python_setup()

add_message_files(FILES Collision.msg CostmapCosts.msg LocalGoal.msg Pedestrian.msg PedestrianArray.msg WorldState.msg)
add_service_files(FILES MakePlan.srv ScoreGoals.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs nav_msgs)
generate_dynamic_reconfigure_options(cfg/ModeSwitcher.cfg cfg/RecoverySelector.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES rl2_core rl2_ros
  CATKIN_DEPENDS ${RL2_CATKIN_COMPONENTS} message_runtime
  DEPENDS OpenCV)

# --- ROS-free core ------------------------------------------------------------------
# Must not include any ROS header: test/python/test_architecture.py checks it.
add_library(rl2_core
  src/core/occupancy_grid.cpp
  src/core/map_loader.cpp
  src/core/distance_field.cpp
  src/core/ray_caster.cpp
  src/core/ray_reference.cpp
  src/core/lidar.cpp
  src/core/navigation_field.cpp
  src/core/crowd.cpp
  src/core/crowd_replay.cpp
  src/core/crowd_orca.cpp
  src/core/orca.cpp
  src/core/diff_drive.cpp
  src/core/motion_model.cpp
  src/core/odometry.cpp
  src/core/world.cpp
  src/core/world_prediction.cpp
  src/core/crowd_prediction.cpp
  src/core/people_tracker.cpp
  src/core/crowd_shield.cpp
  src/core/likelihood_field.cpp
  src/core/particle_filter.cpp
  src/core/costmap.cpp
  src/core/global_planner.cpp
  src/core/dwa.cpp
  src/core/policy_network.cpp
  src/core/policy_batch.cpp
  src/core/scan_input.cpp
  src/core/final_approach.cpp
  src/core/static_guard.cpp
  src/core/scan_alignment.cpp
  src/core/scan_guard.cpp
  src/core/control_filters.cpp
  src/core/controller.cpp
  src/core/control_log.cpp
  src/core/controller_params.cpp
  src/core/command_limiter.cpp
  src/core/localizer_params.cpp
  src/core/costmap_params.cpp
  src/core/rl_planner.cpp
  src/core/safetensors.cpp)
target_include_directories(rl2_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> ${EIGEN3_INCLUDE_DIR})
target_link_libraries(rl2_core PUBLIC ${OpenCV_LIBS} yaml-cpp)
target_compile_options(rl2_core PRIVATE -O3)

# --- Python bindings: rl2._core -----------------------------------------------------
pybind11_add_module(_core
  src/python/core_module.cpp
  src/python/bind_map.cpp
  src/python/bind_raycast.cpp
  src/python/bind_world.cpp
  src/python/bind_localization.cpp
  src/python/bind_navigation.cpp
  src/python/bind_policy.cpp
  src/python/bind_prediction.cpp
  src/python/bind_control.cpp
  src/python/bind_limiter.cpp)
target_link_libraries(_core PRIVATE rl2_core)
set_target_properties(_core PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION})

# --- ROS glue -----------------------------------------------------------------------
add_library(rl2_ros
  src/ros/conversions.cpp
  src/ros/frame_id.cpp
  src/ros/tf_wait.cpp
  src/ros/map_param.cpp
  src/ros/observation_sources.cpp
  src/ros/map_publisher.cpp
  src/ros/scan_simulator.cpp
  src/ros/localizer.cpp
  src/ros/costmap_server.cpp
  src/ros/local_planner.cpp
  src/ros/cmd_limiter.cpp
  src/ros/control_spinner.cpp)
target_include_directories(rl2_ros PUBLIC include ${catkin_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS})
target_link_libraries(rl2_ros PUBLIC rl2_core ${catkin_LIBRARIES} ${PCL_LIBRARIES})
add_dependencies(rl2_ros ${catkin_EXPORTED_TARGETS} ${PROJECT_NAME}_generate_messages_cpp)

add_library(rl2_nodelets
  src/nodelets/map_publisher_nodelet.cpp
  src/nodelets/scan_simulator_nodelet.cpp
  src/nodelets/localizer_nodelet.cpp
  src/nodelets/costmap_nodelet.cpp
  src/nodelets/local_planner_nodelet.cpp
  src/nodelets/cmd_limiter_nodelet.cpp)
target_link_libraries(rl2_nodelets PRIVATE rl2_ros)

add_executable(map_server src/nodes/map_server_node.cpp)
target_link_libraries(map_server PRIVATE rl2_ros)
add_executable(local_planner src/nodes/local_planner_node.cpp)
target_link_libraries(local_planner PRIVATE rl2_ros)

# --- install ------------------------------------------------------------------------
install(TARGETS rl2_core rl2_ros rl2_nodelets
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS map_server local_planner RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS _core LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})
install(DIRECTORY include/rl2/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config maps msg srv DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
file(GLOB RL2_SCRIPTS ${CMAKE_CURRENT_SOURCE_DIR}/scripts/*)
if(RL2_SCRIPTS)
  catkin_install_python(PROGRAMS ${RL2_SCRIPTS} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

# --- tests --------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_core
    test/core/gtest_main.cpp
    test/core/test_occupancy_grid.cpp
    test/core/test_map_loader.cpp
    test/core/test_distance_field.cpp
    test/core/test_ray_caster.cpp
    test/core/test_particle_filter.cpp
    test/core/test_navigation.cpp
    test/core/test_navigation_field.cpp
    test/core/test_policy_network.cpp
    test/core/test_rl_planner.cpp
    test/core/test_static_guard.cpp
    test/core/test_scan_alignment.cpp
    test/core/test_world_prediction.cpp
    test/core/test_crowd_prediction.cpp
    test/core/test_crowd_replay.cpp
    test/core/test_orca.cpp
    test/core/test_crowd_doorway.cpp
    test/core/test_crowd_shield.cpp
    test/core/test_controller.cpp
    test/core/test_command_limiter.cpp
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(test_core rl2_core ${OpenCV_LIBS})
  target_compile_definitions(test_core PRIVATE RL2_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

  # the ROS glue's own helpers that need no running graph (rl2/ros/tf_wait.h)
  catkin_add_gtest(test_ros_glue test/ros/test_tf_wait.cpp)
  target_link_libraries(test_ros_glue rl2_ros)

  find_package(rostest REQUIRED)
  add_rostest(test/ros/map_publisher.test)
  add_rostest(test/ros/sim.test)
  add_rostest(test/ros/sim.test ARGS crowd:=orca)
  add_rostest(test/ros/localizer.test)
  add_rostest(test/ros/localizer_replay.test)
  add_rostest(test/ros/navigation.test)
  add_rostest(test/ros/navigation.test ARGS pedestrians:=30)
  add_rostest(test/ros/navigation.test ARGS method:=rl pedestrians:=30)
  add_rostest(test/ros/navigation.test ARGS method:=rl2 pedestrians:=30)
  add_rostest(test/ros/local_planner.test)
  add_rostest(test/ros/local_planner.test ARGS standalone:=true)
  add_rostest(test/ros/crowd_shield.test)
  add_rostest(test/ros/recovery.test)
  add_rostest(test/ros/rviz.test)
  add_rostest(test/ros/bad_model.test)
  add_rostest(test/ros/navigator_faults.test)
  add_rostest(test/ros/respawn.test)
  add_rostest(test/ros/soak.test)
  add_rostest(test/ros/cmd_limits.test ARGS method:=baseline)
  add_rostest(test/ros/cmd_limits.test ARGS method:=rl)
  add_rostest(test/ros/cmd_limits.test ARGS method:=rl2)
  add_rostest(test/ros/cmd_limits_node.test)
  add_rostest(test/ros/lgfloor_replay.test)
  add_rostest(test/ros/pointcloud.test)
  # planner rl_torch: the committed actor exported to TorchScript by the repo's own command
  set(RL2_TEST_TORCHSCRIPT ${CMAKE_CURRENT_BINARY_DIR}/rl2_test_actor.ts)
  add_custom_command(OUTPUT ${RL2_TEST_TORCHSCRIPT}
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_PYTHON_DESTINATION}
            ${PYTHON_EXECUTABLE} -m rl2.learn.policy --export ${CMAKE_CURRENT_SOURCE_DIR}/models/ppo/model.pt
            --torchscript --out ${RL2_TEST_TORCHSCRIPT}
    DEPENDS _core ${CMAKE_CURRENT_SOURCE_DIR}/models/ppo/model.pt ${CMAKE_CURRENT_SOURCE_DIR}/src/rl2/learn/policy.py)
  add_custom_target(rl2_test_actor_ts DEPENDS ${RL2_TEST_TORCHSCRIPT})
  add_rostest(test/ros/navigation.test ARGS method:=rl2 pedestrians:=30 torch_model:=${RL2_TEST_TORCHSCRIPT}
              DEPENDENCIES rl2_test_actor_ts)
endif()
