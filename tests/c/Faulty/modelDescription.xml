<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Faulty" guid="{5d0c5f1e-0b4a-4a39-9d3e-f4a17c0de001}"
    generationTool="hand-written C (tests/c)" variableNamingConvention="flat" numberOfEventIndicators="0"
    description="Fails on purpose at faultTime: 1 SIGSEGV, 2 abort, 3 hang, 4 fmi2Error">
  <CoSimulation modelIdentifier="Faulty" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="faultTime" valueReference="2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="fault" valueReference="3" causality="parameter" variability="fixed" initial="exact"
        description="0 none, 1 SIGSEGV, 2 abort, 3 hang, 4 fmi2Error">
      <Integer start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
