<launch>
  <!-- The package's demo: the garment on a body driven by CMU motion capture, by the subgraph GCN unless
       model:=skinning or model:=physics. (The cloth super-resolution half joins here when cloth_sr_node exists.) -->
  <arg name="rviz" default="true"/>
  <arg name="motion" default="/usr/share/assimp/models/BVH/01_01.bvh"/>
  <arg name="garment" default="long_sleeves"/>
  <arg name="model" default="gcn"/>
  <include file="$(find garment_prediction)/launch/garment.launch">
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="motion" value="$(arg motion)"/>
    <arg name="garment" value="$(arg garment)"/>
    <arg name="model" value="$(arg model)"/>
  </include>
</launch>
