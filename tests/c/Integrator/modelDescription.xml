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
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies="1"/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
