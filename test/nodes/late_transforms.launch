<!-- Included by the node rostests: a scan's transforms may come late when other tests load both
     cores, so the nodes wait for them longer than a robot would (simulated seconds; the bags
     play at 4x). -->
<launch>
  <param name="slam_graph_node/tf_wait" value="1.0"/>
  <param name="local_maps_node/tf_wait" value="1.0"/>
</launch>
