<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="TipVelocityFeedback" instantiationToken="{dc3e6156-4a33-50d9-a18c-0d24f2d397ef}" description="Khorrami &amp; Zheng outer loop (Eqs. 38-48): static output feedback w = K y on the measured tip velocity y = tipVelocity + sum_i joint[i].rateWeight * joint[i].rate; compute K and the weights with `flexarm design-outer-loop`" generationTool="flexarm 0.1.0" version="0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="TipVelocityFeedback" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" needsCompletedIntegratorStep="false"/>
  <CoSimulation modelIdentifier="TipVelocityFeedback" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" hasEventMode="false"/>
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
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
      <DisplayUnit name="deg/s2" factor="57.29577951308232"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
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
    <Float64 name="time" valueReference="10" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="tipVelocity" valueReference="0" description="Measured tip velocity relative to the last link&apos;s base frame (wire link[N].tip.deflectionRate)" causality="input" variability="continuous" start="0.0" unit="m/s"/>
    <Float64 name="joint[1].rate" valueReference="1" description="Measured rate of joint 1 (used when its rateWeight is not 0)" causality="input" variability="continuous" start="0.0" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="joint[2].rate" valueReference="2" description="Measured rate of joint 2 (used when its rateWeight is not 0)" causality="input" variability="continuous" start="0.0" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="joint[1].w" valueReference="3" description="Outer-loop correction of joint 1&apos;s acceleration (wire InnerLoop joint[1].w)" causality="output" variability="continuous" initial="calculated" unit="rad/s2" displayUnit="deg/s2"/>
    <Float64 name="joint[2].w" valueReference="4" description="Outer-loop correction of joint 2&apos;s acceleration (wire InnerLoop joint[2].w)" causality="output" variability="continuous" initial="calculated" unit="rad/s2" displayUnit="deg/s2"/>
    <Float64 name="joint[1].gain" valueReference="5" description="Output-feedback gain K of joint 1" causality="parameter" variability="tunable" initial="exact" start="0.0" unit="rad/(m.s)"/>
    <Float64 name="joint[2].gain" valueReference="6" description="Output-feedback gain K of joint 2" causality="parameter" variability="tunable" initial="exact" start="0.0" unit="rad/(m.s)"/>
    <Float64 name="joint[1].rateWeight" valueReference="7" description="Weight of joint 1&apos;s rate in y (the output the design assumed)" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="m"/>
    <Float64 name="joint[2].rateWeight" valueReference="8" description="Weight of joint 2&apos;s rate in y (the output the design assumed)" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="m"/>
    <Float64 name="samplePeriod" valueReference="9" description="Sample period of the law: 0 = continuous (the outputs follow the inputs at once); T &gt; 0 = a digital controller, its inputs sampled at multiples of T and its outputs held in between (time events in Model Exchange)" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="s" min="0.0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies="0 1 2" dependenciesKind="dependent dependent dependent"/>
    <Output valueReference="4" dependencies="0 1 2" dependenciesKind="dependent dependent dependent"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
  </ModelStructure>
</fmiModelDescription>
