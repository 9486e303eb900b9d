<!-- The pruning service (seed 000 Algorithm 1) for the local maps of local_maps_node:
     rosservice call /pruning_node/prune "{epsilon_q: 0, gain: 1, penalty: -10, lambda: 0, sort_by_cost: true}"
     Each call's request and reply: rostopic echo /pruning_node/result -->
<launch>
  <node pkg="lifelong_mapping" type="pruning_node" name="pruning_node" output="screen" clear_params="true">
    <param name="local_maps_node" value="local_maps_node"/>  <!-- the node whose local maps are pruned (its ~get_local_maps, ~remove_local_maps); a relative name resolves in this node's namespace -->
    <param name="graph_node" value="slam_graph_node"/>  <!-- the SLAM node whose graph (~get_graph, at each call) u(l) of Eq. 7 is computed on -->
    <!-- render_resolution: m, the render pruning checks; unset, local_maps_node's (the /map it publishes) -->
    <!-- newest_evidence: true, the combination of Eq. 5 in which the newest evidence decides a cell; unset, local_maps_node's -->
    <param name="unreachable_uncertainty" value="100.0"/>  <!-- u(l) of a local map no landmark reaches (Eq. 7) -->
    <param name="service_wait" value="5.0"/>  <!-- s to wait, at each ~prune call, for local_maps_node's services and, with lambda != 0, the graph node's ~get_graph -->
  </node>
</launch>
