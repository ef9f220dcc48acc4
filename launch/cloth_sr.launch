<launch>
  <!-- Free cloth: the physics node streams a coarse simulation on /cloth/lowres_mesh, cloth_sr_node turns it into
       the fine cloth on /cloth/mesh and /cloth/marker (shown beside the coarse one).
       scene:      a file name in config/scenes with a shipped model (flag, cloth_ball)
       model:      the super-resolution model; "none" streams only the coarse simulation
       rviz:       start rviz with config/cloth.rviz
       resolution, substeps: the coarse run; they must match what the model was trained on (32, 5: the models'
                   coarse_grid and coarse_substeps attributes; cloth_sr_node says so at start) -->
  <arg name="scene" default="flag"/>
  <arg name="model" default="$(find garment_prediction)/models/$(arg scene)_sr.h5"/>
  <arg name="rviz" default="true"/>
  <arg name="resolution" default="32"/>
  <arg name="substeps" default="5"/>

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

  <node unless="$(eval model == 'none')" pkg="garment_prediction" type="cloth_sr_node" name="cloth_sr_node"
        output="screen" required="true">
    <env name="OMP_WAIT_POLICY" value="PASSIVE"/>
    <rosparam command="load" file="$(find garment_prediction)/config/cloth_sr.yaml"/>
    <param name="model" value="$(arg model)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find garment_prediction)/config/cloth.rviz"/>
</launch>
