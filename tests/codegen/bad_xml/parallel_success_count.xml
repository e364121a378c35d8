<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
 <BehaviorTree ID="MainTree">
  <Parallel success_count="3" failure_count="1">
   <Action ID="DMP" dmp="scoop"/>
   <Action ID="DMP" dmp="place"/>
  </Parallel>
 </BehaviorTree>
</root>
