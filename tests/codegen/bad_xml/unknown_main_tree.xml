<root BTCPP_format="4" main_tree_to_execute="Main">
 <BehaviorTree ID="MainTree">
  <Action ID="DMP" dmp="scoop"/>
 </BehaviorTree>
</root>
