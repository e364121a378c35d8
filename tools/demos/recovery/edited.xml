<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
    <BehaviorTree ID="MainTree">
        <ReactiveFallback>
            <Sequence name="recover: ball dropped, sweep it back to S0">
                <Condition ID="IsTrue" feature="DROPPED"/>
                <Condition ID="LessEq" feature="SHOVEL" threshold="0.5"/>
                <Inverter name="sweep done: fall through">
                    <Sequence>
                        <Action ID="DMP" dmp="sweep_t0"/>
                        <Action ID="DMP" dmp="sweep_t1"/>
                    </Sequence>
                </Inverter>
            </Sequence>
            <Sequence>
                <Condition ID="LessEq" feature="S0" threshold="0.5"/>
                <Condition ID="IsTrue" feature="S1"/>
                <Condition ID="LessEq" feature="SHOVEL" threshold="0.5"/>
            </Sequence>
            <ReactiveSequence>
                <Condition ID="IsTrue" feature="S0"/>
                <Condition ID="IsTrue" feature="S1"/>
                <Action ID="DMP" dmp="O2_t0"/>
            </ReactiveSequence>
            <ReactiveSequence>
                <Condition ID="IsTrue" feature="S0"/>
                <Condition ID="IsTrue" feature="OBS"/>
                <Action ID="DMP" dmp="O3_t0"/>
            </ReactiveSequence>
            <ReactiveSequence>
                <Condition ID="IsTrue" feature="OBS"/>
                <Condition ID="LessEq" feature="SHOVEL" threshold="0.5"/>
                <Action ID="DMP" dmp="O3_t2"/>
            </ReactiveSequence>
            <ReactiveSequence>
                <Condition ID="IsTrue" feature="S1"/>
                <Action ID="DMP" dmp="O2_t1"/>
            </ReactiveSequence>
            <ReactiveSequence>
                <Condition ID="IsTrue" feature="OBS"/>
                <Action ID="DMP" dmp="O3_t1"/>
            </ReactiveSequence>
            <ReactiveSequence>
                <Condition ID="IsTrue" feature="S0"/>
                <Action ID="DMP" dmp="O1_t0"/>
            </ReactiveSequence>
            <ReactiveSequence>
                <Condition ID="LessEq" feature="SHOVEL" threshold="0.5"/>
                <Action ID="DMP" dmp="O1_t2"/>
            </ReactiveSequence>
            <Action ID="DMP" dmp="O1_t1"/>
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
