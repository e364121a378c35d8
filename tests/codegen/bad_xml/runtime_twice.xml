<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
 <BehaviorTree ID="MainTree">
  <ReactiveSequence>
   <Condition ID="IsTrue" feature="carrying"/>
   <Action ID="DMP" dmp="scoop"/>
  </ReactiveSequence>
 </BehaviorTree>
 <BtdmpRuntime/>
 <BtdmpRuntime/>
</root>
