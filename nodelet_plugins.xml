<!-- The package's nodes as nodelets (src/ros/nodelets.cpp), for a nodelet manager (launch/crowd.launch). Each
     takes the parameters and topics of the node of the same name (docs/nodes.md). -->
<library path="garment_prediction_nodelets">
  <class name="garment_prediction/garment_node" type="gp_ros::GarmentNodelet" base_class_type="nodelet::Nodelet">
    <description>garment_node: /smpl_pose to the garment's mesh and markers (GCN or skinning)</description>
  </class>
  <class name="garment_prediction/smpl_pose_publisher" type="gp_ros::PosePublisherNodelet"
         base_class_type="nodelet::Nodelet">
    <description>smpl_pose_publisher: plays a motion (BVH or procedural) on /smpl_pose</description>
  </class>
  <class name="garment_prediction/mesh_monitor" type="gp_ros::MeshMonitorNodelet" base_class_type="nodelet::Nodelet">
    <description>mesh_monitor: the rate, latency and dropped poses of a garment stream</description>
  </class>
</library>
