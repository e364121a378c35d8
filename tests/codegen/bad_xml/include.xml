<root BTCPP_format="4" main_tree_to_execute="Main">
 <include path="recovery.xml"/>
 <BehaviorTree ID="Main">
  <Action ID="DMP" dmp="scoop"/>
 </BehaviorTree>
</root>
