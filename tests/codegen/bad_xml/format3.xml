<root BTCPP_format="3">
 <BehaviorTree ID="T"><Action ID="DMP" dmp="scoop"/></BehaviorTree>
</root>
