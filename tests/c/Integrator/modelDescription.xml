<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Integrator" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}"
    generationTool="hand-written C (tests/c)" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Integrator" canHandleVariableCommunicationStepSize="true"/>
  <VendorAnnotations>
    <Tool name="SomeOtherTool"><Settings anything="goes"/></Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous">
      <Real start="0"/>
      <Annotations><Tool name="SomeOtherTool"><Widget kind="slider"/></Tool></Annotations>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="2" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="3" causality="parameter" variability="fixed" initial="exact">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="steps" valueReference="4" causality="output" variability="discrete" initial="exact"
        description="Steps taken">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="nIn" valueReference="5" causality="input" variability="discrete">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="nEcho" valueReference="6" causality="output" variability="discrete" description="nIn">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="positive" valueReference="7" causality="output" variability="discrete" initial="exact"
        description="y > 0">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="bIn" valueReference="8" causality="input" variability="discrete">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="bEcho" valueReference="9" causality="output" variability="discrete" description="bIn">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="label" valueReference="10" causality="parameter" variability="fixed" initial="exact"
        description="A String parameter (never read by the master; it refuses to record it)">
      <String start="integrator"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies="1"/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="7" dependencies="6"/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="10" dependencies="9"/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
