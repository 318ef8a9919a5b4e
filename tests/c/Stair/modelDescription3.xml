<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Stair" instantiationToken="{stair-0000-4000-8000-000000000002}"
    description="A counter stepping up every second, ending the simulation at 9 s (tests/c/Stair)">
  <ModelExchange modelIdentifier="Stair"/>
  <CoSimulation modelIdentifier="Stair" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.2"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1" causality="independent" variability="continuous"/>
    <Int32 name="counter" valueReference="0" causality="output" variability="discrete" initial="exact" start="1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="0" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
