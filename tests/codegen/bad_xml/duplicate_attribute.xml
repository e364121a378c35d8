<?xml version="1.0"?>
<root BTCPP_format="4">
 <BehaviorTree ID="Main">
  <Action ID="DMP" dmp="scoop" dmp="place"/>
 </BehaviorTree>
</root>
