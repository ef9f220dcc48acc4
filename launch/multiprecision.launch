<launch>
  <!-- Shows a sequence file, e.g. a multi-precision mesh from gp multiprecision coloured by region
       (low blue, medium grey, high red) on /multiprecision/marker; /multiprecision/mesh carries the labels in
       its values field.
       file:        the .h5 to play (absolute path)
       hold_frame:  >= 0 shows that frame only; -1 plays in a loop
       body_model:  a body model (.h5) to show posed by the file's poses on /multiprecision/body_marker ("": none)
       rviz:        start rviz; rviz_config: its configuration -->
  <arg name="file"/>
  <arg name="hold_frame" default="-1"/>
  <arg name="body_model" default=""/>
  <arg name="rviz" default="true"/>
  <arg name="rviz_config" default="$(find garment_prediction)/config/multiprecision.rviz"/>

  <node pkg="garment_prediction" type="sequence_player" name="sequence_player" ns="multiprecision" output="screen"
        required="true">
    <rosparam command="load" file="$(find garment_prediction)/config/sequence_player.yaml"/>
    <param name="file" value="$(arg file)"/>
    <param name="hold_frame" value="$(arg hold_frame)"/>
    <param name="body_model" value="$(arg body_model)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)"/>
</launch>
