<?xml version="1.0" encoding="UTF-8"?>
<!-- Three hours: an hour at base demand, a peak hour at 1.35x, an hour at
     0.8x. Vehicles per hour per movement at base demand:
     W-E 450, W-S 90, E-W 400, E-S 140, S-W 120, S-E 60. SUMO inserts
     vehicles of a flow at random (probability per second). -->
<routes>
  <vType id="car" length="5" minGap="2.5"/>
  <route id="WE" edges="W2C C2E"/>
  <route id="WS" edges="W2C C2S"/>
  <route id="EW" edges="E2C C2W"/>
  <route id="ES" edges="E2C C2S"/>
  <route id="SW" edges="S2C C2W"/>
  <route id="SE" edges="S2C C2E"/>
  <flow id="WE_1" type="car" route="WE" begin="0" end="3600" probability="0.125" departLane="best"/>
  <flow id="WS_1" type="car" route="WS" begin="0" end="3600" probability="0.025" departLane="best"/>
  <flow id="EW_1" type="car" route="EW" begin="0" end="3600" probability="0.111" departLane="best"/>
  <flow id="ES_1" type="car" route="ES" begin="0" end="3600" probability="0.039" departLane="best"/>
  <flow id="SW_1" type="car" route="SW" begin="0" end="3600" probability="0.033" departLane="best"/>
  <flow id="SE_1" type="car" route="SE" begin="0" end="3600" probability="0.017" departLane="best"/>
  <flow id="WE_2" type="car" route="WE" begin="3600" end="7200" probability="0.169" departLane="best"/>
  <flow id="WS_2" type="car" route="WS" begin="3600" end="7200" probability="0.034" departLane="best"/>
  <flow id="EW_2" type="car" route="EW" begin="3600" end="7200" probability="0.150" departLane="best"/>
  <flow id="ES_2" type="car" route="ES" begin="3600" end="7200" probability="0.053" departLane="best"/>
  <flow id="SW_2" type="car" route="SW" begin="3600" end="7200" probability="0.045" departLane="best"/>
  <flow id="SE_2" type="car" route="SE" begin="3600" end="7200" probability="0.023" departLane="best"/>
  <flow id="WE_3" type="car" route="WE" begin="7200" end="10800" probability="0.100" departLane="best"/>
  <flow id="WS_3" type="car" route="WS" begin="7200" end="10800" probability="0.020" departLane="best"/>
  <flow id="EW_3" type="car" route="EW" begin="7200" end="10800" probability="0.089" departLane="best"/>
  <flow id="ES_3" type="car" route="ES" begin="7200" end="10800" probability="0.031" departLane="best"/>
  <flow id="SW_3" type="car" route="SW" begin="7200" end="10800" probability="0.027" departLane="best"/>
  <flow id="SE_3" type="car" route="SE" begin="7200" end="10800" probability="0.013" departLane="best"/>
</routes>
