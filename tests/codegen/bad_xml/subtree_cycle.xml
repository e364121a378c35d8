<root BTCPP_format="4" main_tree_to_execute="Main">
 <BehaviorTree ID="Main">
  <Fallback>
   <SubTree ID="Recover"/>
   <Action ID="DMP" dmp="scoop"/>
  </Fallback>
 </BehaviorTree>
 <BehaviorTree ID="Recover">
  <Sequence>
   <Condition ID="IsTrue" feature="shovel_empty"/>
   <SubTree ID="Main"/>
  </Sequence>
 </BehaviorTree>
</root>
