<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="InversionFeedforward" instantiationToken="{daae6f11-aa5b-5ff8-b5b4-c4f94d86343c}" description="De Luca &amp; Siciliano inversion feedforward (Eqs. 33-37) from joint measurements only: nominal deflections integrated from Eq. 43 with constant diagonal B_dd and constant B_td estimates" generationTool="flexarm 0.1.0" version="0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="InversionFeedforward" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" needsCompletedIntegratorStep="false"/>
  <CoSimulation modelIdentifier="InversionFeedforward" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" hasEventMode="false"/>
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
    <Float64 name="time" valueReference="55" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="joint[1].angle" valueReference="0" description="Measured angle of joint 1" causality="input" variability="continuous" start="0.0" unit="rad" displayUnit="deg"/>
    <Float64 name="joint[2].angle" valueReference="1" description="Measured angle of joint 2" causality="input" variability="continuous" start="0.0" unit="rad" displayUnit="deg"/>
    <Float64 name="joint[1].rate" valueReference="2" description="Measured rate of joint 1" causality="input" variability="continuous" start="0.0" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="joint[2].rate" valueReference="3" description="Measured rate of joint 2" causality="input" variability="continuous" start="0.0" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="joint[1].angleRef" valueReference="4" description="Desired angle of joint 1" causality="input" variability="continuous" start="0.0" unit="rad" displayUnit="deg"/>
    <Float64 name="joint[2].angleRef" valueReference="5" description="Desired angle of joint 2" causality="input" variability="continuous" start="0.0" unit="rad" displayUnit="deg"/>
    <Float64 name="joint[1].rateRef" valueReference="6" description="Desired rate of joint 1" causality="input" variability="continuous" start="0.0" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="joint[2].rateRef" valueReference="7" description="Desired rate of joint 2" causality="input" variability="continuous" start="0.0" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="joint[1].accelerationRef" valueReference="8" description="Desired acceleration of joint 1" causality="input" variability="continuous" start="0.0" unit="rad/s2" displayUnit="deg/s2"/>
    <Float64 name="joint[2].accelerationRef" valueReference="9" description="Desired acceleration of joint 2" causality="input" variability="continuous" start="0.0" unit="rad/s2" displayUnit="deg/s2"/>
    <Float64 name="joint[1].torque" valueReference="10" description="Inversion-feedforward torque for joint 1" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="joint[2].torque" valueReference="11" description="Inversion-feedforward torque for joint 2" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="link[1].mode[1].qDesired" valueReference="12" description="Nominal modal coordinate (Eq. 43); start value = initial deflection 1 of link 1" causality="output" variability="continuous" initial="exact" start="0.0" unit="m"/>
    <Float64 name="link[1].mode[2].qDesired" valueReference="13" description="Nominal modal coordinate (Eq. 43); start value = initial deflection 2 of link 1" causality="output" variability="continuous" initial="exact" start="0.0" unit="m"/>
    <Float64 name="link[2].mode[1].qDesired" valueReference="14" description="Nominal modal coordinate (Eq. 43); start value = initial deflection 1 of link 2" causality="output" variability="continuous" initial="exact" start="0.0" unit="m"/>
    <Float64 name="link[2].mode[2].qDesired" valueReference="15" description="Nominal modal coordinate (Eq. 43); start value = initial deflection 2 of link 2" causality="output" variability="continuous" initial="exact" start="0.0" unit="m"/>
    <Float64 name="link[1].mode[1].rateDesired" valueReference="16" description="Rate of the nominal modal coordinate 1 of link 1" causality="output" variability="continuous" initial="exact" start="0.0" unit="m/s"/>
    <Float64 name="link[1].mode[2].rateDesired" valueReference="17" description="Rate of the nominal modal coordinate 2 of link 1" causality="output" variability="continuous" initial="exact" start="0.0" unit="m/s"/>
    <Float64 name="link[2].mode[1].rateDesired" valueReference="18" description="Rate of the nominal modal coordinate 1 of link 2" causality="output" variability="continuous" initial="exact" start="0.0" unit="m/s"/>
    <Float64 name="link[2].mode[2].rateDesired" valueReference="19" description="Rate of the nominal modal coordinate 2 of link 2" causality="output" variability="continuous" initial="exact" start="0.0" unit="m/s"/>
    <Float64 name="joint[1].kp" valueReference="20" description="Proportional gain K_P (N.m/rad with gains=1, 1/s2 with gains=2) of joint 1" causality="parameter" variability="tunable" initial="exact" start="1.0"/>
    <Float64 name="joint[2].kp" valueReference="21" description="Proportional gain K_P (N.m/rad with gains=1, 1/s2 with gains=2) of joint 2" causality="parameter" variability="tunable" initial="exact" start="0.04"/>
    <Float64 name="joint[1].kd" valueReference="22" description="Derivative gain K_D (N.m.s/rad with gains=1, 1/s with gains=2) of joint 1" causality="parameter" variability="tunable" initial="exact" start="2.0"/>
    <Float64 name="joint[2].kd" valueReference="23" description="Derivative gain K_D (N.m.s/rad with gains=1, 1/s with gains=2) of joint 2" causality="parameter" variability="tunable" initial="exact" start="0.4"/>
    <Int32 name="gains" valueReference="24" description="1 = constant K_P, K_D (Eq. 37); 2 = K_P(t), K_D(t) of Eqs. 35-36" causality="parameter" variability="fixed" initial="exact" start="1" min="1" max="2"/>
    <Float64 name="solver.maxStep" valueReference="25" description="Largest RK4 step integrating the nominal deflections (Eq. 43)" causality="parameter" variability="tunable" initial="exact" start="0.001" unit="s" min="2.2250738585072014e-308"/>
    <Float64 name="link[1].length" valueReference="26" description="Length of link 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact" start="0.5" unit="m" min="2.2250738585072014e-308"/>
    <Float64 name="link[1].massPerLength" valueReference="27" description="Mass per unit length of link 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact" start="0.2" unit="kg/m" min="2.2250738585072014e-308"/>
    <Float64 name="link[1].EI" valueReference="28" description="Flexural rigidity of link 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact" start="1.0" unit="N.m2" min="2.2250738585072014e-308"/>
    <Float64 name="link[1].dampingFactor" valueReference="29" description="Modal damping of link 1 (the controller&apos;s nominal model): D_jj = dampingFactor * sqrt(K_jj)" causality="parameter" variability="fixed" initial="exact" start="0.1" min="0.0"/>
    <Int32 name="link[1].modeShapes" valueReference="30" description="Assumed modes of link 1 (the controller&apos;s nominal model): 1 = clamped-free, 2 = clamped-mass (tip loaded by everything distal)" causality="parameter" variability="fixed" initial="exact" start="2" min="1" max="2"/>
    <Float64 name="link[2].length" valueReference="31" description="Length of link 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact" start="0.5" unit="m" min="2.2250738585072014e-308"/>
    <Float64 name="link[2].massPerLength" valueReference="32" description="Mass per unit length of link 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact" start="0.2" unit="kg/m" min="2.2250738585072014e-308"/>
    <Float64 name="link[2].EI" valueReference="33" description="Flexural rigidity of link 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact" start="1.0" unit="N.m2" min="2.2250738585072014e-308"/>
    <Float64 name="link[2].dampingFactor" valueReference="34" description="Modal damping of link 2 (the controller&apos;s nominal model): D_jj = dampingFactor * sqrt(K_jj)" causality="parameter" variability="fixed" initial="exact" start="0.1" min="0.0"/>
    <Int32 name="link[2].modeShapes" valueReference="35" description="Assumed modes of link 2 (the controller&apos;s nominal model): 1 = clamped-free, 2 = clamped-mass (tip loaded by everything distal)" causality="parameter" variability="fixed" initial="exact" start="2" min="1" max="2"/>
    <Float64 name="hub[1].mass" valueReference="36" description="Mass of the hub at joint 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="kg" min="0.0"/>
    <Float64 name="hub[2].mass" valueReference="37" description="Mass of the hub at joint 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact" start="1.0" unit="kg" min="0.0"/>
    <Float64 name="hub[1].inertia" valueReference="38" description="Rotor inertia of the hub at joint 1, turning with link 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact" start="0.1" unit="kg.m2" min="0.0"/>
    <Float64 name="hub[2].inertia" valueReference="39" description="Rotor inertia of the hub at joint 2, turning with link 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact" start="0.1" unit="kg.m2" min="0.0"/>
    <Float64 name="payload.mass" valueReference="40" description="Payload mass at the last tip (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact" start="0.1" unit="kg" min="0.0"/>
    <Float64 name="payload.inertia" valueReference="41" description="Payload inertia about its centre, at the last tip (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact" start="0.0005" unit="kg.m2" min="0.0"/>
    <Float64 name="der(link[1].mode[1].qDesired)" valueReference="42" description="Time derivative of link[1].mode[1].qDesired" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="12"/>
    <Float64 name="der(link[1].mode[2].qDesired)" valueReference="43" description="Time derivative of link[1].mode[2].qDesired" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="13"/>
    <Float64 name="der(link[2].mode[1].qDesired)" valueReference="44" description="Time derivative of link[2].mode[1].qDesired" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="14"/>
    <Float64 name="der(link[2].mode[2].qDesired)" valueReference="45" description="Time derivative of link[2].mode[2].qDesired" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="15"/>
    <Float64 name="der(link[1].mode[1].rateDesired)" valueReference="46" description="Time derivative of link[1].mode[1].rateDesired" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="16"/>
    <Float64 name="der(link[1].mode[2].rateDesired)" valueReference="47" description="Time derivative of link[1].mode[2].rateDesired" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="17"/>
    <Float64 name="der(link[2].mode[1].rateDesired)" valueReference="48" description="Time derivative of link[2].mode[1].rateDesired" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="18"/>
    <Float64 name="der(link[2].mode[2].rateDesired)" valueReference="49" description="Time derivative of link[2].mode[2].rateDesired" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="19"/>
    <Float64 name="gravity" valueReference="50" description="Gravitational acceleration in the plane of the arm (the controller&apos;s nominal model) (0: a horizontal arm)" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="m/s2" min="0.0"/>
    <Float64 name="gravityDirection" valueReference="51" description="Direction of gravity in the base frame, from its x axis (the controller&apos;s nominal model) (-90 deg: a vertical plane, y up)" causality="parameter" variability="fixed" initial="exact" start="-1.5707963267948966" unit="rad" displayUnit="deg"/>
    <Boolean name="link[1].geometricStiffening" valueReference="52" description="Whether link 1&apos;s bending stiffens as it spins (the controller&apos;s nominal model): the foreshortening term of the axial displacement (docs/model-notes.md)" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Boolean name="link[2].geometricStiffening" valueReference="53" description="Whether link 2&apos;s bending stiffens as it spins (the controller&apos;s nominal model): the foreshortening term of the axial displacement (docs/model-notes.md)" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="samplePeriod" valueReference="54" description="Sample period of the law: 0 = continuous (the outputs follow the inputs at once); T &gt; 0 = a digital controller, its inputs sampled at multiples of T and its outputs held in between (time events in Model Exchange)" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="s" min="0.0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies="0 1 2 3 4 5 6 7 8 9 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="11" dependencies="0 1 2 3 4 5 6 7 8 9 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="12" dependencies="12" dependenciesKind="constant"/>
    <Output valueReference="13" dependencies="13" dependenciesKind="constant"/>
    <Output valueReference="14" dependencies="14" dependenciesKind="constant"/>
    <Output valueReference="15" dependencies="15" dependenciesKind="constant"/>
    <Output valueReference="16" dependencies="16" dependenciesKind="constant"/>
    <Output valueReference="17" dependencies="17" dependenciesKind="constant"/>
    <Output valueReference="18" dependencies="18" dependenciesKind="constant"/>
    <Output valueReference="19" dependencies="19" dependenciesKind="constant"/>
    <ContinuousStateDerivative valueReference="42" dependencies="16" dependenciesKind="constant"/>
    <ContinuousStateDerivative valueReference="43" dependencies="17" dependenciesKind="constant"/>
    <ContinuousStateDerivative valueReference="44" dependencies="18" dependenciesKind="constant"/>
    <ContinuousStateDerivative valueReference="45" dependencies="19" dependenciesKind="constant"/>
    <ContinuousStateDerivative valueReference="46" dependencies="8 9 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="47" dependencies="8 9 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="48" dependencies="8 9 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="49" dependencies="8 9 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="42"/>
    <InitialUnknown valueReference="43"/>
    <InitialUnknown valueReference="44"/>
    <InitialUnknown valueReference="45"/>
    <InitialUnknown valueReference="46"/>
    <InitialUnknown valueReference="47"/>
    <InitialUnknown valueReference="48"/>
    <InitialUnknown valueReference="49"/>
  </ModelStructure>
</fmiModelDescription>
