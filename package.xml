<?xml version="1.0"?>
<package format="3">
  <name>garment_prediction</name>
  <version>0.1.0</version>
  <description>
    Real-time garment prediction on a moving SMPL body and super-resolution of coarse cloth, after
    "multi-precision fabric modeling": a ROS-free core library (body, motion, garments, physics, learning),
    thin ROS nodes, and the gp command-line tool.
  </description>
  <maintainer email="maintainers@garment-prediction.org">garment_prediction developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_msgs</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>

  <depend>eigen</depend>
  <depend>cgal</depend>
  <depend>assimp</depend>
  <depend>hdf5</depend>
  <depend>yaml-cpp</depend>
  <depend>bullet</depend>
  <depend>suitesparse</depend>
  <build_depend>cli11</build_depend>

  <exec_depend>rosbag</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>rosbash</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>assimp-testmodels</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-h5py</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
