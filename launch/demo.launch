<launch>
  <!-- The package's demo: the garment on a body driven by CMU motion capture, by the subgraph GCN unless
       model:=skinning or model:=physics; with cloth:=flag (or cloth_ball) the free-cloth half runs beside it
       (cloth_sr.launch: the coarse simulation and its super-resolution; shown by config/cloth.rviz). -->
  <arg name="rviz" default="true"/>
  <arg name="motion" default="/usr/share/assimp/models/BVH/01_01.bvh"/>
  <arg name="joint_map" default="cmu"/>  <!-- cmu | second_life | mixamo or a YAML path (garment.launch) -->
  <arg name="garment" default="long_sleeves"/>
  <arg name="model" default="gcn"/>
  <arg name="cloth" default="none"/>
  <arg name="rate_hz" default="0"/>  <!-- pose rate [Hz]; 0: the motion's own (120 Hz for the CMU files) -->
  <arg name="body_clearance_m" default=""/>  <!-- the GCN's garment pushed out of the body [m] (garment.launch) -->
  <include file="$(find garment_prediction)/launch/garment.launch">
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="motion" value="$(arg motion)"/>
    <arg name="joint_map" value="$(arg joint_map)"/>
    <arg name="garment" value="$(arg garment)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="rate_hz" value="$(arg rate_hz)"/>
    <arg name="body_clearance_m" value="$(arg body_clearance_m)"/>
  </include>
  <include unless="$(eval cloth == 'none')" file="$(find garment_prediction)/launch/cloth_sr.launch">
    <arg name="scene" value="$(arg cloth)"/>
    <arg name="rviz" value="$(arg rviz)"/>
  </include>
</launch>
