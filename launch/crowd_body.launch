<launch>
  <!-- Body `index` of crowd.launch, then (included again) the bodies after it up to `bodies`: roslaunch has no
       loop. Its motion is the index-th of the list below, in turn; its poses are offset by index x spacing_m. -->
  <arg name="index"/>
  <arg name="bodies"/>
  <arg name="rate_hz"/>
  <arg name="garment"/>
  <arg name="model"/>
  <arg name="spacing_m"/>
  <arg name="manager"/>
  <arg name="monitor_s"/>
  <arg name="monitor_dir"/>
  <arg name="bvh" value="/usr/share/assimp/models/BVH"/>
  <arg name="maps" value="$(find garment_prediction)/config/joint_maps"/>
  <arg name="turn" value="$(eval index % 6)"/>
  <arg name="motion" value="$(eval [bvh + '/01_01.bvh', 'procedural:walk', bvh + '/01_03.bvh', 'procedural:arm_raise', bvh + '/Boxing_Toes.bvh', 'procedural:random'][turn])"/>
  <arg name="joint_map" value="$(eval [maps + '/cmu.yaml', '', maps + '/cmu.yaml', '', maps + '/motion_analysis.yaml', ''][turn])"/>
  <arg name="pkg" value="$(find garment_prediction)"/>
  <arg name="offset_x" value="$(eval index * spacing_m)"/>

  <group ns="body$(arg index)">
    <node pkg="nodelet" type="nodelet" name="smpl_pose_publisher" output="screen"
          args="load garment_prediction/smpl_pose_publisher $(arg manager)">
      <rosparam command="load" file="$(arg pkg)/config/pose_publisher.yaml"/>
      <param name="motion" value="$(arg motion)"/>
      <param name="joint_map" value="$(arg joint_map)"/>
      <param name="body_model" value="$(arg pkg)/models/mannequin.h5"/>
      <param name="rate_hz" value="$(arg rate_hz)"/>
      <param name="body_id" value="body$(arg index)"/>
      <param name="publish_tf" value="false"/>
      <param name="start_at_origin" value="true"/>
      <rosparam param="offset_m" subst_value="true">[$(arg offset_x), 0.0, 0.0]</rosparam>
    </node>
    <node pkg="nodelet" type="nodelet" name="garment_node" output="screen"
          args="load garment_prediction/garment_node $(arg manager)">
      <rosparam command="load" file="$(arg pkg)/config/garment.yaml"/>
      <param name="model" value="$(arg model)"/>
      <param name="body_model" value="$(arg pkg)/models/mannequin.h5"/>
      <param name="garment" value="$(arg pkg)/models/$(arg garment).obj"/>
      <param name="gcn_model" value="$(arg pkg)/models/$(arg garment)_gcn.h5"/>
      <remap from="garment/marker" to="/crowd/marker"/>
      <remap from="garment/body_marker" to="/crowd/marker"/>
    </node>
    <node if="$(eval monitor_s > 0)" pkg="nodelet" type="nodelet" name="mesh_monitor" output="screen"
          args="load garment_prediction/mesh_monitor $(arg manager)">
      <param name="duration_s" value="$(arg monitor_s)"/>
      <param name="warmup_s" value="3.0"/>
      <param name="summary_file" value="$(arg monitor_dir)/body$(arg index).txt"/>
      <param name="diagnostics_name" value="crowd_manager: /body$(arg index) garment"/>
      <param name="shutdown_when_done" value="false"/>
    </node>
  </group>

  <include if="$(eval index + 1 &lt; bodies)" file="$(arg pkg)/launch/crowd_body.launch">
    <arg name="index" value="$(eval index + 1)"/>
    <arg name="bodies" value="$(arg bodies)"/>
    <arg name="rate_hz" value="$(arg rate_hz)"/>
    <arg name="garment" value="$(arg garment)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="spacing_m" value="$(arg spacing_m)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="monitor_s" value="$(arg monitor_s)"/>
    <arg name="monitor_dir" value="$(arg monitor_dir)"/>
  </include>
</launch>
