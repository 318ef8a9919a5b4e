<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="InnerLoop" guid="{4395f5fb-ad99-5b09-ba89-79cc76f9a75b}" description="Khorrami &amp; Zheng inner loop (Eqs. 34-37): feedback linearisation of the O(1) rigid dynamics of the nominal arm, u = D(theta) v + h(theta, theta&apos;), v = theta_ref&apos;&apos; - K1 (theta - theta_ref) - K2 (theta&apos; - theta_ref&apos;) + w" generationTool="flexarm 0.1.0" version="0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="InnerLoop" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="InnerLoop" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="1/s2">
      <BaseUnit s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="kg/m">
      <BaseUnit kg="1" m="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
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
    <ScalarVariable name="joint[1].accelerationRef" valueReference="8" description="Desired acceleration of joint 1" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s2" displayUnit="deg/s2"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].accelerationRef" valueReference="9" description="Desired acceleration of joint 2" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s2" displayUnit="deg/s2"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].w" valueReference="10" description="Outer-loop correction added to v_1" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s2" displayUnit="deg/s2"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].w" valueReference="11" description="Outer-loop correction added to v_2" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s2" displayUnit="deg/s2"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].torque" valueReference="12" description="Inner-loop torque for joint 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].torque" valueReference="13" description="Inner-loop torque for joint 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].k1" valueReference="14" description="Position gain K_i1 of joint 1" causality="parameter" variability="tunable" initial="exact">
      <Real start="100.0" unit="1/s2"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].k1" valueReference="15" description="Position gain K_i1 of joint 2" causality="parameter" variability="tunable" initial="exact">
      <Real start="100.0" unit="1/s2"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].k2" valueReference="16" description="Rate gain K_i2 of joint 1" causality="parameter" variability="tunable" initial="exact">
      <Real start="20.0" unit="1/s"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].k2" valueReference="17" description="Rate gain K_i2 of joint 2" causality="parameter" variability="tunable" initial="exact">
      <Real start="20.0" unit="1/s"/>
    </ScalarVariable>
    <ScalarVariable name="scaling" valueReference="18" description="1 = torques in SI as Eqs. 24/26 require (u = D v + h); 2 = Eq. 22 as printed (u_1 scaled by rho_2/rho_1)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="1" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].length" valueReference="19" description="Length of link 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.6" unit="m" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].massPerLength" valueReference="20" description="Mass per unit length of link 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.8333333333333333" unit="kg/m" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].length" valueReference="21" description="Length of link 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0" unit="m" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].massPerLength" valueReference="22" description="Mass per unit length of link 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.15" unit="kg/m" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="hub[1].mass" valueReference="23" description="Mass of the hub at joint 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="kg" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="hub[2].mass" valueReference="24" description="Mass of the hub at joint 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="kg" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="hub[1].inertia" valueReference="25" description="Rotor inertia of the hub at joint 1, turning with link 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.847386" unit="kg.m2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="hub[2].inertia" valueReference="26" description="Rotor inertia of the hub at joint 2, turning with link 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="kg.m2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="payload.mass" valueReference="27" description="Payload mass at the last tip (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="kg" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="payload.inertia" valueReference="28" description="Payload inertia about its centre, at the last tip (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="kg.m2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gravity" valueReference="29" description="Gravitational acceleration in the plane of the arm (the controller&apos;s nominal model) (0: a horizontal arm)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m/s2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gravityDirection" valueReference="30" description="Direction of gravity in the base frame, from its x axis (the controller&apos;s nominal model) (-90 deg: a vertical plane, y up)" causality="parameter" variability="fixed" initial="exact">
      <Real start="-1.5707963267948966" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="samplePeriod" valueReference="31" description="Sample period of the law: 0 = continuous (the outputs follow the inputs at once); T &gt; 0 = a digital controller, its inputs sampled at multiples of T and its outputs held in between (time events in Model Exchange)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="s" min="0.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="13" dependencies="1 2 3 4 5 6 7 8 9 10 11 12" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="14" dependencies="1 2 3 4 5 6 7 8 9 10 11 12" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="13"/>
      <Unknown index="14"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
