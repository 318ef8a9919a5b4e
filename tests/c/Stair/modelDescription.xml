<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Stair" guid="{stair-0000-4000-8000-000000000002}"
    description="A counter stepping up every second, ending the simulation at 9 s (tests/c/Stair)" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="Stair"/>
  <CoSimulation modelIdentifier="Stair" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.2"/>
  <ModelVariables>
    <ScalarVariable name="counter" valueReference="0" causality="output" variability="discrete" initial="exact"><Integer start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1" dependencies=""/></Outputs>
  </ModelStructure>
</fmiModelDescription>
