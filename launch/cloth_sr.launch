<launch>
  <!-- Free cloth: the physics node streams a coarse simulation on /cloth/lowres_mesh.
       scene: a file name in config/scenes (flag, cloth_ball, ball_through_cloth)
       model: the super-resolution model (not available yet: only the simulation runs)
       rviz:  start rviz with config/cloth.rviz -->
  <arg name="scene" default="flag"/>
  <arg name="model" default="none"/>
  <arg name="rviz" default="true"/>
  <arg name="resolution" default="0"/>
  <arg name="substeps" default="0"/>

  <node pkg="garment_prediction" type="cloth_sim_node" name="cloth_sim_node" output="screen" required="true">
    <!-- OpenMP's threads spin while they wait by default: with another process on a core that made a step 3.7x
         slower (trousers: 189 against 51 ms; 76 ms passive, gp simulate with a core busy). -->
    <env name="OMP_WAIT_POLICY" value="PASSIVE"/>
    <rosparam command="load" file="$(find garment_prediction)/config/cloth_sim.yaml"/>
    <param name="scene" value="$(find garment_prediction)/config/scenes/$(arg scene).yaml"/>
    <param name="package_dir" value="$(find garment_prediction)"/>
    <param name="resolution" value="$(arg resolution)"/>
    <param name="substeps" value="$(arg substeps)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find garment_prediction)/config/cloth.rviz"/>
</launch>
