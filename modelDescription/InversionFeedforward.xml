<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="InversionFeedforward" guid="{daae6f11-aa5b-5ff8-b5b4-c4f94d86343c}" description="De Luca &amp; Siciliano inversion feedforward (Eqs. 33-37) from joint measurements only: nominal deflections integrated from Eq. 43 with constant diagonal B_dd and constant B_td estimates" generationTool="flexarm 0.1.0" version="0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="InversionFeedforward" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="InversionFeedforward" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m2">
      <BaseUnit kg="1" m="3" s="-2"/>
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
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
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
    <ScalarVariable name="joint[1].torque" valueReference="10" description="Inversion-feedforward torque for joint 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].torque" valueReference="11" description="Inversion-feedforward torque for joint 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].mode[1].qDesired" valueReference="12" description="Nominal modal coordinate (Eq. 43); start value = initial deflection 1 of link 1" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].mode[2].qDesired" valueReference="13" description="Nominal modal coordinate (Eq. 43); start value = initial deflection 2 of link 1" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].mode[1].qDesired" valueReference="14" description="Nominal modal coordinate (Eq. 43); start value = initial deflection 1 of link 2" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].mode[2].qDesired" valueReference="15" description="Nominal modal coordinate (Eq. 43); start value = initial deflection 2 of link 2" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].mode[1].rateDesired" valueReference="16" description="Rate of the nominal modal coordinate 1 of link 1" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].mode[2].rateDesired" valueReference="17" description="Rate of the nominal modal coordinate 2 of link 1" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].mode[1].rateDesired" valueReference="18" description="Rate of the nominal modal coordinate 1 of link 2" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].mode[2].rateDesired" valueReference="19" description="Rate of the nominal modal coordinate 2 of link 2" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].kp" valueReference="20" description="Proportional gain K_P (N.m/rad with gains=1, 1/s2 with gains=2) of joint 1" causality="parameter" variability="tunable" initial="exact">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].kp" valueReference="21" description="Proportional gain K_P (N.m/rad with gains=1, 1/s2 with gains=2) of joint 2" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.04"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].kd" valueReference="22" description="Derivative gain K_D (N.m.s/rad with gains=1, 1/s with gains=2) of joint 1" causality="parameter" variability="tunable" initial="exact">
      <Real start="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].kd" valueReference="23" description="Derivative gain K_D (N.m.s/rad with gains=1, 1/s with gains=2) of joint 2" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="gains" valueReference="24" description="1 = constant K_P, K_D (Eq. 37); 2 = K_P(t), K_D(t) of Eqs. 35-36" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="1" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="solver.maxStep" valueReference="25" description="Largest RK4 step integrating the nominal deflections (Eq. 43)" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.001" unit="s" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].length" valueReference="26" description="Length of link 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" unit="m" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].massPerLength" valueReference="27" description="Mass per unit length of link 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.2" unit="kg/m" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].EI" valueReference="28" description="Flexural rigidity of link 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0" unit="N.m2" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].dampingFactor" valueReference="29" description="Modal damping of link 1 (the controller&apos;s nominal model): D_jj = dampingFactor * sqrt(K_jj)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].modeShapes" valueReference="30" description="Assumed modes of link 1 (the controller&apos;s nominal model): 1 = clamped-free, 2 = clamped-mass (tip loaded by everything distal)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="2" min="1" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].length" valueReference="31" description="Length of link 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" unit="m" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].massPerLength" valueReference="32" description="Mass per unit length of link 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.2" unit="kg/m" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].EI" valueReference="33" description="Flexural rigidity of link 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0" unit="N.m2" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].dampingFactor" valueReference="34" description="Modal damping of link 2 (the controller&apos;s nominal model): D_jj = dampingFactor * sqrt(K_jj)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].modeShapes" valueReference="35" description="Assumed modes of link 2 (the controller&apos;s nominal model): 1 = clamped-free, 2 = clamped-mass (tip loaded by everything distal)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="2" min="1" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="hub[1].mass" valueReference="36" description="Mass of the hub at joint 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="kg" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="hub[2].mass" valueReference="37" description="Mass of the hub at joint 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0" unit="kg" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="hub[1].inertia" valueReference="38" description="Rotor inertia of the hub at joint 1, turning with link 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" unit="kg.m2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="hub[2].inertia" valueReference="39" description="Rotor inertia of the hub at joint 2, turning with link 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" unit="kg.m2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="payload.mass" valueReference="40" description="Payload mass at the last tip (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" unit="kg" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="payload.inertia" valueReference="41" description="Payload inertia about its centre, at the last tip (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0005" unit="kg.m2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="der(link[1].mode[1].qDesired)" valueReference="42" description="Time derivative of link[1].mode[1].qDesired" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="13"/>
    </ScalarVariable>
    <ScalarVariable name="der(link[1].mode[2].qDesired)" valueReference="43" description="Time derivative of link[1].mode[2].qDesired" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="14"/>
    </ScalarVariable>
    <ScalarVariable name="der(link[2].mode[1].qDesired)" valueReference="44" description="Time derivative of link[2].mode[1].qDesired" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="15"/>
    </ScalarVariable>
    <ScalarVariable name="der(link[2].mode[2].qDesired)" valueReference="45" description="Time derivative of link[2].mode[2].qDesired" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="16"/>
    </ScalarVariable>
    <ScalarVariable name="der(link[1].mode[1].rateDesired)" valueReference="46" description="Time derivative of link[1].mode[1].rateDesired" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="17"/>
    </ScalarVariable>
    <ScalarVariable name="der(link[1].mode[2].rateDesired)" valueReference="47" description="Time derivative of link[1].mode[2].rateDesired" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="18"/>
    </ScalarVariable>
    <ScalarVariable name="der(link[2].mode[1].rateDesired)" valueReference="48" description="Time derivative of link[2].mode[1].rateDesired" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="19"/>
    </ScalarVariable>
    <ScalarVariable name="der(link[2].mode[2].rateDesired)" valueReference="49" description="Time derivative of link[2].mode[2].rateDesired" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="20"/>
    </ScalarVariable>
    <ScalarVariable name="gravity" valueReference="50" description="Gravitational acceleration in the plane of the arm (the controller&apos;s nominal model) (0: a horizontal arm)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m/s2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gravityDirection" valueReference="51" description="Direction of gravity in the base frame, from its x axis (the controller&apos;s nominal model) (-90 deg: a vertical plane, y up)" causality="parameter" variability="fixed" initial="exact">
      <Real start="-1.5707963267948966" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].geometricStiffening" valueReference="52" description="Whether link 1&apos;s bending stiffens as it spins (the controller&apos;s nominal model): the foreshortening term of the axial displacement (docs/model-notes.md)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].geometricStiffening" valueReference="53" description="Whether link 2&apos;s bending stiffens as it spins (the controller&apos;s nominal model): the foreshortening term of the axial displacement (docs/model-notes.md)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="samplePeriod" valueReference="54" description="Sample period of the law: 0 = continuous (the outputs follow the inputs at once); T &gt; 0 = a digital controller, its inputs sampled at multiples of T and its outputs held in between (time events in Model Exchange)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="s" min="0.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="11" dependencies="1 2 3 4 5 6 7 8 9 10 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="12" dependencies="1 2 3 4 5 6 7 8 9 10 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="13" dependencies="13" dependenciesKind="constant"/>
      <Unknown index="14" dependencies="14" dependenciesKind="constant"/>
      <Unknown index="15" dependencies="15" dependenciesKind="constant"/>
      <Unknown index="16" dependencies="16" dependenciesKind="constant"/>
      <Unknown index="17" dependencies="17" dependenciesKind="constant"/>
      <Unknown index="18" dependencies="18" dependenciesKind="constant"/>
      <Unknown index="19" dependencies="19" dependenciesKind="constant"/>
      <Unknown index="20" dependencies="20" dependenciesKind="constant"/>
    </Outputs>
    <Derivatives>
      <Unknown index="43" dependencies="17" dependenciesKind="constant"/>
      <Unknown index="44" dependencies="18" dependenciesKind="constant"/>
      <Unknown index="45" dependencies="19" dependenciesKind="constant"/>
      <Unknown index="46" dependencies="20" dependenciesKind="constant"/>
      <Unknown index="47" dependencies="9 10 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="48" dependencies="9 10 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="49" dependencies="9 10 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="50" dependencies="9 10 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
