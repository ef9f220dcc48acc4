<launch>
  <!-- A body driven by motion capture (or a procedural motion) wearing a garment, optionally shown in rviz.
       motion:  a BVH file or procedural:walk | procedural:arm_raise | procedural:random
       joint_map: the BVH's skeleton convention: cmu | second_life | mixamo (config/joint_maps/<name>.yaml), or a
                path to a YAML joint map (config/joint_maps/cmu.yaml documents the format)
       garment: long_sleeves | short_sleeves | trousers, or a path to an OBJ fitted to the body's rest pose
       model:   the garment predictor: gcn (the subgraph GCN, garment_node with models/<garment>_gcn.h5, or gcn_model),
                skinning (linear blend skinning of the bound garment, garment_node) or
                physics (the cloth simulator driven by /smpl_pose, cloth_sim_node with config/scenes/<garment>.yaml);
                garment_node refuses any other value with an error naming it
       rviz:    start rviz with config/garment.rviz
       body_clearance_m: if given, the GCN's garment pushed out of the body to this clearance [m] (< 0: off),
                over config/garment.yaml's
       publish_poses: false leaves /smpl_pose to you (a pose estimator, a rosbag)
       pose_queue: if given, garment_node's pose queue over config/garment.yaml's (many for a bag replayed faster
                than the node computes: every pose, in order)
       pose_source: bvh (smpl_pose_publisher plays `motion`) or tf (tf_pose_source reads a live skeleton from tf:
                the frames named by joint_map with tf_prefix, moving in tf_world_frame; config/tf_pose_source.yaml) -->
  <arg name="motion" default="/usr/share/assimp/models/BVH/01_01.bvh"/>
  <arg name="joint_map" default="cmu"/>
  <arg name="garment" default="long_sleeves"/>
  <arg name="model" default="gcn"/>
  <arg name="rviz" default="true"/>
  <arg name="body_clearance_m" default=""/>
  <arg name="pose_queue" default=""/>
  <arg name="gcn_model" default="$(find garment_prediction)/models/$(arg garment)_gcn.h5"/>
  <arg name="body_model" default="$(find garment_prediction)/models/mannequin.h5"/>
  <arg name="rate_hz" default="0"/>
  <arg name="loop" default="true"/>
  <arg name="publish_poses" default="true"/>
  <arg name="pose_source" default="bvh"/>
  <arg name="tf_prefix" default=""/>
  <arg name="tf_world_frame" default="world"/>
  <arg name="tf_rest_pose" default="zero"/>
  <arg name="joint_map_file" default="$(eval joint_map if joint_map.endswith('.yaml') else find('garment_prediction') + '/config/joint_maps/' + joint_map + '.yaml')"/>
  <arg name="garment_file" default="$(eval garment if garment.endswith('.obj') else find('garment_prediction') + '/models/' + garment + '.obj')"/>
  <arg name="live_garment_file" default="$(eval garment if garment.endswith('.obj') else find('garment_prediction') + '/models/' + garment + '_live.obj')"/>

  <node if="$(eval publish_poses and pose_source == 'bvh')" pkg="garment_prediction" type="smpl_pose_publisher" name="smpl_pose_publisher"
        output="screen" required="true">
    <rosparam command="load" file="$(find garment_prediction)/config/pose_publisher.yaml"/>
    <param name="motion" value="$(arg motion)"/>
    <param name="body_model" value="$(arg body_model)"/>
    <param name="joint_map" value="$(arg joint_map_file)"/>
    <param name="rate_hz" value="$(arg rate_hz)"/>
    <param name="loop" value="$(arg loop)"/>
  </node>

  <node if="$(eval publish_poses and pose_source == 'tf')" pkg="garment_prediction" type="tf_pose_source"
        name="tf_pose_source" output="screen" required="true">
    <rosparam command="load" file="$(find garment_prediction)/config/tf_pose_source.yaml"/>
    <param name="joint_map" value="$(arg joint_map_file)"/>
    <param name="body_model" value="$(arg body_model)"/>
    <param name="frame_prefix" value="$(arg tf_prefix)"/>
    <param name="world_frame" value="$(arg tf_world_frame)"/>
    <param name="rest_pose" value="$(arg tf_rest_pose)"/>
  </node>

  <node unless="$(eval model == 'physics')" pkg="garment_prediction" type="garment_node" name="garment_node"
        output="screen" required="true">
    <rosparam command="load" file="$(find garment_prediction)/config/garment.yaml"/>
    <param name="model" value="$(arg model)"/>
    <param name="body_model" value="$(arg body_model)"/>
    <param name="garment" value="$(arg garment_file)"/>
    <param name="gcn_model" value="$(arg gcn_model)"/>
    <param if="$(eval body_clearance_m != '')" name="body_clearance_m" value="$(arg body_clearance_m)"/>
    <param if="$(eval pose_queue != '')" name="pose_queue" value="$(arg pose_queue)"/>
  </node>

  <node if="$(eval model == 'physics')" pkg="garment_prediction" type="cloth_sim_node" name="cloth_sim_node"
        output="screen" required="true">
    <!-- OpenMP's threads spin while they wait by default: with another process on a core that made a step 3.7x
         slower (trousers: 189 against 51 ms; 76 ms passive, gp simulate with a core busy). -->
    <env name="OMP_WAIT_POLICY" value="PASSIVE"/>
    <rosparam command="load" file="$(find garment_prediction)/config/cloth_sim.yaml"/>
    <!-- Live: a 2.5k-vertex cut of the garment (models/<garment>_live.obj) at XPBD 12 substeps x 4 sweeps, without
         self-collision, so a step (16 ms idle, 26-29 ms with a core busy: docs/nodes.md) fits the 33 ms frame; not
         the scene's truth setting (VBD 4 x 20 with self-collision on the 10k shirt, 0.4 s a frame). -->
    <param name="garment" value="$(arg live_garment_file)"/>
    <param name="method" value="xpbd"/>
    <param name="substeps" value="12"/>
    <param name="stretch_iterations" value="4"/>
    <param name="scene" value="$(find garment_prediction)/config/scenes/$(arg garment).yaml"/>
    <param name="package_dir" value="$(find garment_prediction)"/>
    <param name="drive_from_topic" value="true"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find garment_prediction)/config/garment.rviz"/>
</launch>
