<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
 <BehaviorTree ID="MainTree">
  <Inverter>
   <Condition ID="IsTrue" feature="carrying"/>
   <Condition ID="IsTrue" feature="shovel_empty"/>
  </Inverter>
 </BehaviorTree>
</root>
