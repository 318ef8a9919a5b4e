<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Spring3" instantiationToken="{spring3-0000-4000-8000-000000000003}" description="A torsional spring-damper written in C (FMI 3.0, not made by flexarm)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Spring3" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <Float64 name="angle" valueReference="0" causality="input" start="0"/>
    <Float64 name="rate" valueReference="1" causality="input" start="0"/>
    <Float64 name="torque" valueReference="2" causality="output"/>
    <Float64 name="k" valueReference="3" causality="parameter" variability="fixed" start="0.2"/>
    <Float64 name="d" valueReference="4" causality="parameter" variability="fixed" start="0.05"/>
    <Float64 name="time" valueReference="5" causality="independent"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies="0 1"/>
  </ModelStructure>
</fmiModelDescription>
