<root BTCPP_format="4">
 <BehaviorTree ID="A">
  <Action ID="DMP" dmp="scoop"/>
 </BehaviorTree>
 <BehaviorTree ID="B">
  <Action ID="DMP" dmp="place"/>
 </BehaviorTree>
</root>
