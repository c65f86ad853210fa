<?xml version="1.0" encoding="UTF-8"?>
<!-- W: lane 0 right and through, lane 1 through. E: lane 0 through, lane 1
     a left-turn lane. S: one lane, right and left. -->
<connections>
  <connection from="W2C" to="C2S" fromLane="0" toLane="0"/>
  <connection from="W2C" to="C2E" fromLane="0" toLane="0"/>
  <connection from="W2C" to="C2E" fromLane="1" toLane="1"/>
  <connection from="E2C" to="C2W" fromLane="0" toLane="0"/>
  <connection from="E2C" to="C2S" fromLane="1" toLane="0"/>
  <connection from="S2C" to="C2E" fromLane="0" toLane="0"/>
  <connection from="S2C" to="C2W" fromLane="0" toLane="1"/>
</connections>
