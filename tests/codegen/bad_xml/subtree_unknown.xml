<root BTCPP_format="4" main_tree_to_execute="Main">
 <BehaviorTree ID="Main">
  <Fallback>
   <SubTree ID="Recovery"/>
   <Action ID="DMP" dmp="scoop"/>
  </Fallback>
 </BehaviorTree>
</root>
