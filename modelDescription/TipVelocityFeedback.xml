<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="TipVelocityFeedback" guid="{d9d40345-73c7-56be-99d9-e7dbe867f9d3}" description="Khorrami &amp; Zheng outer loop (Eqs. 38-48): static output feedback w = K y on the measured tip velocity y = tipVelocity + jointRateWeight * jointRate; compute K with `flexarm design-outer-loop`" generationTool="flexarm 0.1.0" version="0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="TipVelocityFeedback" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="TipVelocityFeedback" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad/(m.s)">
      <BaseUnit m="-1" s="-1" rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Messages of status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages of status fmi2Discard"/>
    <Category name="logStatusError" description="Messages of status fmi2Error"/>
    <Category name="logStatusFatal" description="Messages of status fmi2Fatal"/>
    <Category name="logAll" description="All messages, including informational ones (fmi2OK)"/>
  </LogCategories>
  <ModelVariables>
    <ScalarVariable name="tipVelocity" valueReference="0" description="Measured tip velocity relative to the last link&apos;s base frame (wire link[N].tip.deflectionRate)" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="jointRate" valueReference="1" description="Measured rate of the last joint (used when jointRateWeight is not 0)" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].w" valueReference="2" description="Outer-loop correction of joint 1&apos;s acceleration (wire InnerLoop joint[1].w)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].w" valueReference="3" description="Outer-loop correction of joint 2&apos;s acceleration (wire InnerLoop joint[2].w)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].gain" valueReference="4" description="Output-feedback gain K of joint 1" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.0" unit="rad/(m.s)"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].gain" valueReference="5" description="Output-feedback gain K of joint 2" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.0" unit="rad/(m.s)"/>
    </ScalarVariable>
    <ScalarVariable name="jointRateWeight" valueReference="6" description="y = tipVelocity + jointRateWeight * jointRate; L_N adds the joint&apos;s own contribution" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1 2"/>
      <Unknown index="4" dependencies="1 2"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="4"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
