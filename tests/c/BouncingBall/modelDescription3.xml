<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="BouncingBall" instantiationToken="{bouncing-ball-0000-4000-8000-000000000001}"
    description="A bouncing ball (tests/c/BouncingBall)">
  <ModelExchange modelIdentifier="BouncingBall"/>
  <CoSimulation modelIdentifier="BouncingBall" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="7" causality="independent" variability="continuous"/>
    <Float64 name="h" valueReference="0" causality="output" variability="continuous" initial="exact" start="1"/>
    <Float64 name="der(h)" valueReference="1" causality="local" variability="continuous" derivative="0"/>
    <Float64 name="v" valueReference="2" causality="output" variability="continuous" initial="exact" start="0"/>
    <Float64 name="der(v)" valueReference="3" causality="local" variability="continuous" derivative="2"/>
    <Float64 name="g" valueReference="4" causality="parameter" variability="fixed" start="-9.81"/>
    <Float64 name="e" valueReference="5" causality="parameter" variability="tunable" start="0.7"/>
    <Float64 name="v_min" valueReference="6" causality="parameter" variability="fixed" start="0.1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="0" dependencies=""/>
    <Output valueReference="2" dependencies=""/>
    <ContinuousStateDerivative valueReference="1" dependencies="2"/>
    <ContinuousStateDerivative valueReference="3" dependencies=""/>
    <EventIndicator valueReference="0"/>
  </ModelStructure>
</fmiModelDescription>
