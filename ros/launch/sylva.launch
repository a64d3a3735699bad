<!-- sylva_ros: vegetation masks / scores, labelled scans and grid maps (docs/cli.md "sylva_ros").
     roslaunch ros/launch/sylva.launch model:=$PWD/data/models/rellis-ouster-structure/model.json -->
<launch>
  <arg name="image" default="/camera/image_raw"/>
  <arg name="camera_info" default="/camera/camera_info"/>
  <arg name="nir" default="/camera/nir"/>
  <arg name="use_nir" default="false"/>
  <arg name="points" default="/os1_cloud_node/points"/>
  <arg name="method" default="spreading"/>
  <arg name="model" default=""/>
  <arg name="organise" default="ouster"/>
  <arg name="node" default="sylva_ros"/>
  <node pkg="sylva" type="sylva_ros" name="$(arg node)" output="screen" required="true">
    <remap from="image" to="$(arg image)"/>
    <remap from="camera_info" to="$(arg camera_info)"/>
    <remap from="nir" to="$(arg nir)"/>
    <remap from="points" to="$(arg points)"/>
    <param name="method" value="$(arg method)"/>
    <param name="model" value="$(arg model)"/>
    <param name="organise" value="$(arg organise)"/>
    <param name="use_nir" value="$(arg use_nir)"/>
    <param name="resolution" value="0.2"/>
    <param name="length" value="40"/>
    <param name="queue" value="1"/>
  </node>
</launch>
