<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
    <BehaviorTree ID="MainTree">
        <ReactiveFallback name="root">
            <SubTree ID="Recover" _autoremap="false"/>
            <ReactiveSequence>
                <Condition ID="IsTrue" feature="carrying"/>
                <Parallel success_count="1" failure_count="2">
                    <Action ID="DMP" dmp="place"/>
                    <Timeout msec="800"><DMP dmp="place_s1"/></Timeout>
                </Parallel>
            </ReactiveSequence>
            <RetryUntilSuccessful num_attempts="2">
                <Inverter><LessEq feature="speed" threshold="0.25"/></Inverter>
            </RetryUntilSuccessful>
            <SequenceWithMemory><Action ID="DMP" dmp="scoop"/></SequenceWithMemory>
        </ReactiveFallback>
    </BehaviorTree>
    <BehaviorTree ID="Recover">
        <ReactiveSequence name="recover">
            <Condition ID="IsTrue" feature="carrying"/>
            <Condition ID="Greater" feature="ball_seen" threshold="0.5"/>
            <Action ID="DMP" dmp="sweep"/>
            <Fallback><Action ID="DMP" dmp="sweep_s0"/><Sequence><Action ID="DMP" dmp="scoop"/></Sequence></Fallback>
        </ReactiveSequence>
    </BehaviorTree>
</root>
