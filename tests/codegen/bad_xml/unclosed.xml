<root BTCPP_format="4">
 <BehaviorTree ID="A">
  <Action ID="DMP" dmp="scoop"/>
