<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="JointPD" guid="{a3da02cc-3cb7-5002-a792-cea21beb7e7f}" description="Independent joint PD: u = K_P (theta_ref - theta) + K_D (theta_ref&apos; - theta&apos;) + feedforward (the baseline of both papers; defaults: De Luca &amp; Siciliano Eq. 42)" generationTool="flexarm 0.1.0" version="0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="JointPD" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="JointPD" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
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
    <ScalarVariable name="joint[1].angle" valueReference="0" description="Measured angle of joint 1" causality="input" variability="continuous">
      <Real start="0.0" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].angle" valueReference="1" description="Measured angle of joint 2" causality="input" variability="continuous">
      <Real start="0.0" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].rate" valueReference="2" description="Measured rate of joint 1" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].rate" valueReference="3" description="Measured rate of joint 2" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].angleRef" valueReference="4" description="Desired angle of joint 1" causality="input" variability="continuous">
      <Real start="0.0" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].angleRef" valueReference="5" description="Desired angle of joint 2" causality="input" variability="continuous">
      <Real start="0.0" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].rateRef" valueReference="6" description="Desired rate of joint 1" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].rateRef" valueReference="7" description="Desired rate of joint 2" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].torqueFeedforward" valueReference="8" description="Feedforward torque added for joint 1" causality="input" variability="continuous">
      <Real start="0.0" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].torqueFeedforward" valueReference="9" description="Feedforward torque added for joint 2" causality="input" variability="continuous">
      <Real start="0.0" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].torque" valueReference="10" description="PD torque for joint 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].torque" valueReference="11" description="PD torque for joint 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].kp" valueReference="12" description="Proportional gain of joint 1" causality="parameter" variability="tunable" initial="exact">
      <Real start="1.0" unit="N.m/rad"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].kp" valueReference="13" description="Proportional gain of joint 2" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.04" unit="N.m/rad"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].kd" valueReference="14" description="Derivative gain of joint 1" causality="parameter" variability="tunable" initial="exact">
      <Real start="2.0" unit="N.m.s/rad"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].kd" valueReference="15" description="Derivative gain of joint 2" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.4" unit="N.m.s/rad"/>
    </ScalarVariable>
    <ScalarVariable name="samplePeriod" valueReference="16" description="Sample period of the law: 0 = continuous (the outputs follow the inputs at once); T &gt; 0 = a digital controller, its inputs sampled at multiples of T and its outputs held in between (time events in Model Exchange)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="s" min="0.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="11" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="12" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="11"/>
      <Unknown index="12"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
