<?xml version="1.0" encoding="UTF-8"?>
<!-- Three green phases with clearances of their own (73-s cycle):
     A  the arterial, the E left turns permissive (g):  30 s, yellow 3, all-red 2
     S  the side street:                               20 s, yellow 4, all-red 1
     L  the E left turns protected:                    10 s, yellow 3
     The E left-turn lane is green in A and in L: two greens per cycle.
     Link indices: 0 W right, 1 W through (lane 0), 2 W through (lane 1),
     3 E through, 4 E left, 5 S right, 6 S left. -->
<tlLogics>
  <tlLogic id="C" type="static" programID="tee" offset="0">
    <phase duration="30" state="GGGGgrr"/>
    <phase duration="3" state="yyyyyrr"/>
    <phase duration="2" state="rrrrrrr"/>
    <phase duration="20" state="rrrrrGG"/>
    <phase duration="4" state="rrrrryy"/>
    <phase duration="1" state="rrrrrrr"/>
    <phase duration="10" state="rrrrGrr"/>
    <phase duration="3" state="rrrryrr"/>
  </tlLogic>
  <connection from="W2C" to="C2S" fromLane="0" toLane="0" tl="C" linkIndex="0"/>
  <connection from="W2C" to="C2E" fromLane="0" toLane="0" tl="C" linkIndex="1"/>
  <connection from="W2C" to="C2E" fromLane="1" toLane="1" tl="C" linkIndex="2"/>
  <connection from="E2C" to="C2W" fromLane="0" toLane="0" tl="C" linkIndex="3"/>
  <connection from="E2C" to="C2S" fromLane="1" toLane="0" tl="C" linkIndex="4"/>
  <connection from="S2C" to="C2E" fromLane="0" toLane="0" tl="C" linkIndex="5"/>
  <connection from="S2C" to="C2W" fromLane="0" toLane="1" tl="C" linkIndex="6"/>
</tlLogics>
