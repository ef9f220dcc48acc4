cmake_minimum_required(VERSION 3.16)
project(garment_prediction C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# The package builds where it runs: the GCN's fused pass needs this machine's vector units (AVX2/AVX-512). All or
# nothing: Eigen's alignment differs with the instruction set, so translation units built differently cannot share
# Eigen objects.
option(GP_NATIVE "build for this machine's CPU (-march=native)" ON)
if(GP_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs geometry_msgs visualization_msgs diagnostic_msgs diagnostic_updater tf2_ros
  message_generation)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(assimp REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(PkgConfig REQUIRED)
# CHOLMOD (SuiteSparse): the Newton solver's supernodal Cholesky; Eigen's simplicial one took 1.1 s per factor of
# the 10k shirt's Hessian.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
pkg_check_modules(BULLET REQUIRED bullet)

add_message_files(FILES SmplPose.msg TriangleMesh.msg)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES garment_prediction_core garment_prediction_ros
  CATKIN_DEPENDS roscpp std_msgs geometry_msgs visualization_msgs diagnostic_msgs diagnostic_updater tf2_ros
    message_runtime
  DEPENDS EIGEN3)

# ---- core: no ROS ---------------------------------------------------------------------------------------
add_library(garment_prediction_core
  src/core/multiprecision/adaptive_loop.cpp
  src/core/util/adaptive_threads.cpp
  src/core/util/atomic_file.cpp
  src/core/physics/body_collider.cpp
  src/core/physics/body_projection.cpp
  src/core/body/arm_clearance.cpp
  src/core/body/body_model.cpp
  src/core/body/body_primitive.cpp
  src/core/physics/cloth_material.cpp
  src/core/physics/cloth_quality.cpp
  src/core/physics/cloth_scene.cpp
  src/core/physics/cloth_sequence.cpp
  src/core/physics/layered_grading.cpp
  src/core/physics/edge_face_crossings.cpp
  src/core/physics/contour_untangling.cpp
  src/core/physics/sequence_distance.cpp
  src/core/physics/cloth_solver.cpp
  src/core/physics/solver_config.cpp
  src/core/physics/solver_config_yaml.cpp
  src/core/physics/solver/cloth_constraints.cpp
  src/core/physics/solver/contact_planes.cpp
  src/core/physics/solver/implicit_system.cpp
  src/core/physics/solver/newton_method.cpp
  src/core/physics/solver/projective_method.cpp
  src/core/physics/solver/substep_method.cpp
  src/core/physics/solver/vbd_coarse.cpp
  src/core/physics/solver/self_contacts.cpp
  src/core/physics/solver/vbd_method.cpp
  src/core/physics/solver/xpbd_method.cpp
  src/core/mesh/vertex_smoothing.cpp
  src/core/mesh/closest_point.cpp
  src/core/mesh/curvature.cpp
  src/core/multiprecision/deformation_degree.cpp
  src/core/physics/primitive_collider.cpp
  src/core/physics/self_contact.cpp
  src/core/physics/mesh_collider.cpp
  src/core/motion/bvh_clip.cpp
  src/core/garment/garment_binding.cpp
  src/core/garment/garment_generator.cpp
  src/core/garment/garment_openings.cpp
  src/core/garment/garment_skinner.cpp
  src/core/runtime/garment_stream.cpp
  src/core/util/file_limits.cpp
  src/core/util/h5_io.cpp
  src/core/body/mannequin.cpp
  src/core/mesh/mesh_io.cpp
  src/core/mesh/mesh_processing.cpp
  src/core/mesh/mesh_topology.cpp
  src/core/mesh/mesh_transfer.cpp
  src/core/mesh/self_intersection.cpp
  src/core/mesh/spatial_order.cpp
  src/core/motion/motion.cpp
  src/core/motion/motion_source.cpp
  src/core/motion/motion_variation.cpp
  src/core/motion/pose_playback.cpp
  src/core/multiprecision/multiprecision_mesh.cpp
  src/core/multiprecision/multiprecision_sequence.cpp
  src/core/body/pose_gate.cpp
  src/core/motion/procedural_motion.cpp
  src/core/multiprecision/region_coarsening.cpp
  src/core/util/progress.cpp
  src/core/util/timed_split.cpp
  src/core/util/yaml_file.cpp
  src/core/motion/joint_map.cpp
  src/core/motion/retarget.cpp
  src/core/motion/skeleton_frames.cpp
  src/core/body/rotation.cpp
  src/core/body/smpl_body.cpp
  src/core/body/smpl_joints.cpp
  src/core/body/smpl_pose.cpp
  src/core/body/sparse_weights.cpp
  src/core/mesh/triangle_mesh.cpp
  src/core/physics/scene_run.cpp
  src/core/learn/dataset/garment_dataset.cpp
  src/core/learn/dataset/gcn_dataset.cpp
  src/core/learn/gcn/gcn_features.cpp
  src/core/learn/gcn/gcn_forward.cpp
  src/core/learn/gcn/gcn_model.cpp
  src/core/learn/gcn/gcn_predictor.cpp
  src/core/learn/gcn/packed_dense.cpp
  src/core/learn/sr/geometry_image.cpp
  src/core/learn/sr/square_parameterization.cpp
  src/core/learn/dataset/sr_dataset.cpp
  src/core/learn/gcn/subgraph_aggregation.cpp
  src/core/learn/gcn/subgraph_sampler.cpp)
target_include_directories(garment_prediction_core PUBLIC include)
target_include_directories(garment_prediction_core SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS} ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(garment_prediction_core
  PUBLIC Eigen3::Eigen
  PRIVATE CGAL::CGAL assimp::assimp ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES} yaml-cpp OpenMP::OpenMP_CXX
  ${CHOLMOD_LIBRARY})
target_compile_definitions(garment_prediction_core PRIVATE CGAL_DISABLE_ROUNDING_MATH_CHECK)

# ---- training: LibTorch, only here (its headers stay in these sources) ----------------------------------
find_package(Torch REQUIRED)
add_library(garment_prediction_learn src/core/learn/gcn/gcn_trainer.cpp src/core/learn/gcn/gcn_torch_net.cpp
  src/core/learn/gcn/penetration_term.cpp src/core/learn/gcn/state_noise.cpp
  src/core/learn/sr/sr_model.cpp src/core/learn/sr/sr_predictor.cpp src/core/learn/sr/sr_trainer.cpp)
target_link_libraries(garment_prediction_learn PUBLIC garment_prediction_core PRIVATE ${TORCH_LIBRARIES})

# ---- the bench: what the comparisons share (error metrics) and the peers compared with (Bullet's cloth, the
# TailorNet-style MLP), above the core and the learned side --------------------------------------------------
add_library(garment_prediction_bench src/bench/garment_errors.cpp src/bench/bullet_cloth.cpp src/bench/mlp_baseline.cpp
  src/bench/nearest_frame_oracle.cpp)
target_include_directories(garment_prediction_bench SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
target_link_libraries(garment_prediction_bench PUBLIC garment_prediction_core PRIVATE ${BULLET_LIBRARIES} ${TORCH_LIBRARIES})

# ---- the gp CLI ---------------------------------------------------------------------------------------
add_executable(gp src/tools/gp.cpp src/tools/gp/make_body.cpp src/tools/gp/make_garment.cpp
  src/tools/gp/body_info.cpp src/tools/gp/retarget.cpp src/tools/gp/simulate.cpp src/tools/gp/compare.cpp src/tools/gp/quality.cpp src/tools/gp/multiprecision.cpp
  src/tools/gp/bench_skin.cpp src/tools/gp/bench_sim.cpp src/tools/gp/dataset.cpp src/tools/gp/dataset_sr.cpp src/tools/gp/train_gcn.cpp
  src/tools/gp/train_mlp.cpp src/tools/gp/train_sr.cpp src/tools/gp/eval_gcn.cpp src/tools/gp/eval_sr.cpp src/tools/gp/bench_stream.cpp src/tools/gp/bench_truth.cpp
  src/tools/gp/bench_projection.cpp
  src/tools/malloc_count.cpp)
target_link_libraries(gp garment_prediction_learn garment_prediction_bench CLI11::CLI11)
target_compile_definitions(gp PRIVATE GP_DATA_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(gp PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

# ---- ROS adapters and nodes --------------------------------------------------------------------------
add_library(garment_prediction_ros
  src/ros/cloth_sim_node.cpp
  src/ros/garment_node.cpp
  src/ros/mesh_monitor.cpp
  src/ros/msg_conversion.cpp
  src/ros/pose_publisher.cpp
  src/ros/rate_stats.cpp
  src/ros/ros_params.cpp
  src/ros/sequence_player.cpp
  src/ros/tf_pose_source.cpp)
target_include_directories(garment_prediction_ros PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(garment_prediction_ros PUBLIC garment_prediction_core ${catkin_LIBRARIES})
add_dependencies(garment_prediction_ros ${PROJECT_NAME}_generate_messages_cpp)

foreach(node garment_node smpl_pose_publisher mesh_monitor cloth_sim_node sequence_player tf_pose_source)
  add_executable(${node} src/nodes/${node}.cpp)
  target_link_libraries(${node} garment_prediction_ros)
endforeach()
# The same nodes as nodelets (nodelet_plugins.xml), for managers that pass messages by pointer (crowd.launch).
# Debian's nodelet loads plugins through ROS 2's pluginlib: it finds them in the ament index on AMENT_PREFIX_PATH
# (the env hook puts the devel or install space there), not through rospack. Its CMake configs need ament's Python
# package, which Debian does not ship with them: the headers and libraries are found directly.
find_path(NODELET_INCLUDE_DIR nodelet/nodelet.h REQUIRED)
find_path(PLUGINLIB_INCLUDE_DIR pluginlib/class_list_macros.hpp PATH_SUFFIXES pluginlib REQUIRED)
find_path(CLASS_LOADER_INCLUDE_DIR class_loader/class_loader.hpp PATH_SUFFIXES class_loader REQUIRED)
find_path(RCPPUTILS_INCLUDE_DIR rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils REQUIRED)
find_path(RCUTILS_INCLUDE_DIR rcutils/shared_library.h PATH_SUFFIXES rcutils REQUIRED)
find_library(NODELET_LIBRARY nodeletlib REQUIRED)
find_library(CLASS_LOADER_LIBRARY class_loader REQUIRED)
find_library(CONSOLE_BRIDGE_LIBRARY console_bridge REQUIRED)
add_library(garment_prediction_nodelets src/ros/nodelets.cpp)
target_include_directories(garment_prediction_nodelets SYSTEM PRIVATE ${NODELET_INCLUDE_DIR} ${PLUGINLIB_INCLUDE_DIR}
  ${CLASS_LOADER_INCLUDE_DIR} ${RCPPUTILS_INCLUDE_DIR} ${RCUTILS_INCLUDE_DIR})
target_link_libraries(garment_prediction_nodelets garment_prediction_ros ${NODELET_LIBRARY} ${CLASS_LOADER_LIBRARY}
  ${CONSOLE_BRIDGE_LIBRARY})
set(ament_index share/ament_index/resource_index)
file(WRITE ${CATKIN_DEVEL_PREFIX}/${ament_index}/packages/${PROJECT_NAME} "")
file(WRITE ${CATKIN_DEVEL_PREFIX}/${ament_index}/nodelet__pluginlib__plugin/${PROJECT_NAME}
  "share/${PROJECT_NAME}/nodelet_plugins.xml")
configure_file(nodelet_plugins.xml ${CATKIN_DEVEL_PREFIX}/share/${PROJECT_NAME}/nodelet_plugins.xml COPYONLY)
set(GP_AMENT_PREFIX ${CATKIN_DEVEL_PREFIX})
catkin_add_env_hooks(50.ament_prefix SHELLS sh DIRECTORY ${PROJECT_SOURCE_DIR}/cmake/env-hooks)
# The one node that runs LibTorch (convolutions through oneDNN): the others do not load it.
add_executable(cloth_sr_node src/nodes/cloth_sr_node.cpp src/ros/cloth_sr_node.cpp)
target_link_libraries(cloth_sr_node garment_prediction_ros garment_prediction_learn)

# Debian's rosrun ignores executables below <package>/build/, where this package builds (build/devel): when the
# build tree is inside the source tree, link the executables from <package>/.rosrun/ so rosrun finds them.
string(FIND "${CATKIN_DEVEL_PREFIX}/" "${PROJECT_SOURCE_DIR}/build/" devel_in_source)
if(devel_in_source EQUAL 0)
  set(rosrun_dir ${PROJECT_SOURCE_DIR}/.rosrun)
  add_custom_target(rosrun_links ALL
    COMMAND ${CMAKE_COMMAND} -E make_directory ${rosrun_dir}
    COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:gp> ${rosrun_dir}/gp
    COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:garment_node> ${rosrun_dir}/garment_node
    COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:smpl_pose_publisher> ${rosrun_dir}/smpl_pose_publisher
    COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:mesh_monitor> ${rosrun_dir}/mesh_monitor
    COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:cloth_sim_node> ${rosrun_dir}/cloth_sim_node
    COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:sequence_player> ${rosrun_dir}/sequence_player
    COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:cloth_sr_node> ${rosrun_dir}/cloth_sr_node
    COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:tf_pose_source> ${rosrun_dir}/tf_pose_source
    DEPENDS gp garment_node smpl_pose_publisher mesh_monitor cloth_sim_node sequence_player cloth_sr_node tf_pose_source)
endif()

install(TARGETS garment_prediction_core garment_prediction_learn garment_prediction_ros garment_prediction_nodelets
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS gp garment_node smpl_pose_publisher mesh_monitor cloth_sim_node sequence_player cloth_sr_node tf_pose_source
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/garment_prediction/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config models DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY ${CATKIN_DEVEL_PREFIX}/${ament_index} DESTINATION share/ament_index)
catkin_install_python(PROGRAMS scripts/convert_smpl_model.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# ---- tests --------------------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  catkin_add_gtest(test_core
    test/test_bench.cpp
    test/test_body.cpp
    test/test_contact.cpp
    test/test_implicit.cpp
    test/test_garment.cpp
    test/test_hostile_files.cpp
    test/test_io.cpp
    test/test_dataset.cpp
    test/test_gcn.cpp
    test/test_gcn_predictor.cpp
    test/test_mesh.cpp
    test/test_motion.cpp
    test/test_retarget.cpp
    test/test_multiprecision.cpp
    test/test_sim.cpp
    test/test_sr.cpp
    test/test_state_noise.cpp
    test/test_stream.cpp
    test/test_truth.cpp
    test/test_vbd.cpp
    test/test_main.cpp
    src/tools/malloc_count.cpp)
  # test_hostile_files.cpp writes HDF5 files that claim what they do not hold.
  target_include_directories(test_core SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(test_core garment_prediction_learn garment_prediction_bench ${TORCH_LIBRARIES} ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
  # test_sr.cpp reaches into the SR network's modules (src/core/learn/sr/sr_network.h), test_state_noise.cpp into
  # the GCN trainer's state noise (src/core/learn/gcn/state_noise.h).
  target_include_directories(test_core PRIVATE src/tools src/core/learn/sr src/core/learn/gcn)
  target_compile_definitions(test_core PRIVATE
    GP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GP_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp"
    GP_BIN_DIR="${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION}")
  add_dependencies(test_core gp)

  add_rostest_gtest(test_garment_node test/garment_node.test test/test_garment_node.cpp)
  target_link_libraries(test_garment_node garment_prediction_ros ${GTEST_LIBRARIES})
  add_dependencies(test_garment_node garment_node smpl_pose_publisher cloth_sim_node tf_pose_source)
  target_compile_definitions(test_garment_node PRIVATE GP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_rostest(test/pipeline.test DEPENDENCIES test_garment_node)
  add_rostest_gtest(test_crowd test/crowd.test test/test_crowd.cpp)
  target_link_libraries(test_crowd garment_prediction_ros ${GTEST_LIBRARIES})
  add_dependencies(test_crowd garment_node garment_prediction_nodelets)
  target_compile_definitions(test_crowd PRIVATE GP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_rostest(test/tf_pose_source.test DEPENDENCIES test_garment_node tf_pose_source garment_node)
  add_rostest(test/garment_physics.test DEPENDENCIES test_garment_node cloth_sim_node)
  add_rostest(test/garment_node_gcn.test DEPENDENCIES test_garment_node garment_node)
  add_rostest(test/cloth_sim.test DEPENDENCIES test_garment_node cloth_sim_node)
  add_rostest(test/cloth_sr.test DEPENDENCIES test_garment_node cloth_sim_node cloth_sr_node)
  add_rostest(test/cloth_sr_node.test DEPENDENCIES test_garment_node cloth_sr_node)
  # A small multi-precision file for the sequence player's rostest, made by the tools it tests.
  set(mp_fixture ${CMAKE_BINARY_DIR}/test_data/flag10_mp.h5)
  add_custom_command(OUTPUT ${mp_fixture}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/test_data
    COMMAND $<TARGET_FILE:gp> simulate --scene ${PROJECT_SOURCE_DIR}/config/scenes/flag.yaml --resolution 10
            --frames 12 --out ${CMAKE_BINARY_DIR}/test_data/flag10.h5 > /dev/null 2>&1
    COMMAND $<TARGET_FILE:gp> multiprecision --in ${CMAKE_BINARY_DIR}/test_data/flag10.h5 --out ${mp_fixture}
            --samples 4 > /dev/null 2>&1
    DEPENDS gp)
  add_custom_target(mp_fixture DEPENDS ${mp_fixture})
  add_rostest(test/sequence_player.test ARGS file:=${mp_fixture} DEPENDENCIES test_garment_node sequence_player mp_fixture)
endif()
