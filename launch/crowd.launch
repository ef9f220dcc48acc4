<launch>
  <!-- Several dressed bodies at once, each in its own namespace (/body0/smpl_pose, /body0/garment/mesh, ...) with
       its own motion, side by side, all as nodelets in one manager (messages passed by pointer; the standalone
       nodes stay for garment.launch). Every body's markers also go to /crowd/marker, one rviz display for all.
       bodies:  how many (body K plays the K-th of the shipped captures and procedural motions, in turn)
       rate_hz: the pose rate of every body [Hz] (0: each motion's own)
       garment, model: as in garment.launch (gcn or skinning)
       spacing_m: the bodies' offset from each other, along SMPL's x [m]
       threads: the manager's worker threads (each nodelet's callbacks run one at a time, nodelets side by side)
       rviz:    start rviz with config/crowd.rviz
       monitor_s: if > 0, a mesh_monitor nodelet per body measures its stream for this long after 3 s and writes
                monitor_dir/body<K>.txt (what scripts/demo reports of a crowd) -->
  <arg name="bodies" default="4"/>
  <arg name="rate_hz" default="60"/>
  <arg name="garment" default="long_sleeves"/>
  <arg name="model" default="gcn"/>
  <arg name="spacing_m" default="2.0"/>
  <arg name="threads" default="2"/>
  <arg name="rviz" default="true"/>
  <arg name="monitor_s" default="0"/>
  <arg name="monitor_dir" default="/tmp"/>

  <node pkg="nodelet" type="nodelet" name="crowd_manager" args="manager" output="screen" required="true">
    <param name="num_worker_threads" value="$(arg threads)"/>
  </node>
  <include if="$(eval bodies > 0)" file="$(find garment_prediction)/launch/crowd_body.launch">
    <arg name="index" value="0"/>
    <arg name="bodies" value="$(arg bodies)"/>
    <arg name="rate_hz" value="$(arg rate_hz)"/>
    <arg name="garment" value="$(arg garment)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="spacing_m" value="$(arg spacing_m)"/>
    <arg name="manager" value="/crowd_manager"/>
    <arg name="monitor_s" value="$(arg monitor_s)"/>
    <arg name="monitor_dir" value="$(arg monitor_dir)"/>
  </include>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find garment_prediction)/config/crowd.rviz"/>
</launch>
