<root BTCPP_format="4" main_tree_to_execute="Main">
 <BehaviorTree ID="Main">
  <Action ID="DMP" dmp="scoop"/>
 </BehaviorTree>
 <BehaviorTree ID="Main">
  <Action ID="DMP" dmp="place"/>
 </BehaviorTree>
</root>
