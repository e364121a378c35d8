<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
    <BehaviorTree ID="MainTree">
        <ReactiveFallback>
            <ReactiveSequence>
                <Condition ID="IsTrue" feature="carrying"/>
                <Action ID="DMP" dmp="place"/>
            </ReactiveSequence>
            <Action ID="DMP" dmp="scoop"/>
        </ReactiveFallback>
    </BehaviorTree>
    <TreeNodesModel>
        <Action ID="DMP">
            <input_port name="dmp" type="std::string">action id (model.json "actions"): plays its DMP chain</input_port>
        </Action>
        <Condition ID="IsTrue">
            <input_port name="feature" type="std::string">feature name (model.json "features")</input_port>
        </Condition>
        <Condition ID="LessEq">
            <input_port name="feature" type="std::string">feature name (model.json "features")</input_port>
            <input_port name="threshold" type="double">Success when feature &lt;= threshold</input_port>
        </Condition>
        <Condition ID="Greater">
            <input_port name="feature" type="std::string">feature name (model.json "features")</input_port>
            <input_port name="threshold" type="double">Success when feature &gt; threshold</input_port>
        </Condition>
    </TreeNodesModel>
</root>
