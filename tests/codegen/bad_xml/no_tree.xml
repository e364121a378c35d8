<root BTCPP_format="4">
 <TreeNodesModel/>
</root>
