<root BTCPP_format="4">
 <BehaviorTree ID="Main">
  <Action ID="DMP" dmp="scoop"/>
 </BehaviorTree>
</root>
<root BTCPP_format="4"/>
