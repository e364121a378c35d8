<root main_tree_to_execute="T">
 <BehaviorTree ID="T"><Action ID="DMP" dmp="scoop"/></BehaviorTree>
</root>
