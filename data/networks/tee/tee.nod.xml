<?xml version="1.0" encoding="UTF-8"?>
<!-- The tee: a signalized T-junction C of a two-lane arterial (W-E) and a
     one-lane side street from the south whose arm is 90 m long, shorter
     than a 150-m camera range. -->
<nodes>
  <node id="C" x="0" y="0" type="traffic_light"/>
  <node id="W" x="-400" y="0" type="priority"/>
  <node id="E" x="400" y="0" type="priority"/>
  <node id="S" x="0" y="-90" type="priority"/>
</nodes>
