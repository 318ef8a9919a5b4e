<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="InversionFeedback" guid="{fee009ff-558d-5f7f-8b32-562e46171946}" description="De Luca &amp; Siciliano joint-based inversion feedback (Eqs. 19 and 22, clamped case) on the full measured state, with its own nominal arm" generationTool="flexarm 0.1.0" version="0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="InversionFeedback" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="InversionFeedback" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
    <ScalarVariable name="link[1].mode[1].q" valueReference="4" description="Measured modal coordinate 1 of link 1" causality="input" variability="continuous">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].mode[2].q" valueReference="5" description="Measured modal coordinate 2 of link 1" causality="input" variability="continuous">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].mode[1].q" valueReference="6" description="Measured modal coordinate 1 of link 2" causality="input" variability="continuous">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].mode[2].q" valueReference="7" description="Measured modal coordinate 2 of link 2" causality="input" variability="continuous">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].mode[1].rate" valueReference="8" description="Measured rate of modal coordinate 1 of link 1" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].mode[2].rate" valueReference="9" description="Measured rate of modal coordinate 2 of link 1" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].mode[1].rate" valueReference="10" description="Measured rate of modal coordinate 1 of link 2" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].mode[2].rate" valueReference="11" description="Measured rate of modal coordinate 2 of link 2" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].angleRef" valueReference="12" description="Desired angle of joint 1" causality="input" variability="continuous">
      <Real start="0.0" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].angleRef" valueReference="13" description="Desired angle of joint 2" causality="input" variability="continuous">
      <Real start="0.0" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].rateRef" valueReference="14" description="Desired rate of joint 1" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].rateRef" valueReference="15" description="Desired rate of joint 2" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].accelerationRef" valueReference="16" description="Desired acceleration of joint 1" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s2" displayUnit="deg/s2"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].accelerationRef" valueReference="17" description="Desired acceleration of joint 2" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s2" displayUnit="deg/s2"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].torque" valueReference="18" description="Inversion-feedback torque for joint 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].torque" valueReference="19" description="Inversion-feedback torque for joint 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].kp" valueReference="20" description="Proportional gain K_P (Eq. 22) of joint 1" causality="parameter" variability="tunable" initial="exact">
      <Real start="1.0" unit="1/s2"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].kp" valueReference="21" description="Proportional gain K_P (Eq. 22) of joint 2" causality="parameter" variability="tunable" initial="exact">
      <Real start="4.0" unit="1/s2"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].kd" valueReference="22" description="Derivative gain K_D (Eq. 22) of joint 1" causality="parameter" variability="tunable" initial="exact">
      <Real start="2.0" unit="1/s"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].kd" valueReference="23" description="Derivative gain K_D (Eq. 22) of joint 2" causality="parameter" variability="tunable" initial="exact">
      <Real start="4.0" unit="1/s"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].length" valueReference="24" description="Length of link 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" unit="m" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].massPerLength" valueReference="25" description="Mass per unit length of link 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.2" unit="kg/m" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].EI" valueReference="26" description="Flexural rigidity of link 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0" unit="N.m2" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].dampingFactor" valueReference="27" description="Modal damping of link 1 (the controller&apos;s nominal model): D_jj = dampingFactor * sqrt(K_jj)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].modeShapes" valueReference="28" description="Assumed modes of link 1 (the controller&apos;s nominal model): 1 = clamped-free, 2 = clamped-mass (tip loaded by everything distal)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="2" min="1" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].length" valueReference="29" description="Length of link 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" unit="m" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].massPerLength" valueReference="30" description="Mass per unit length of link 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.2" unit="kg/m" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].EI" valueReference="31" description="Flexural rigidity of link 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0" unit="N.m2" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].dampingFactor" valueReference="32" description="Modal damping of link 2 (the controller&apos;s nominal model): D_jj = dampingFactor * sqrt(K_jj)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].modeShapes" valueReference="33" description="Assumed modes of link 2 (the controller&apos;s nominal model): 1 = clamped-free, 2 = clamped-mass (tip loaded by everything distal)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="2" min="1" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="hub[1].mass" valueReference="34" description="Mass of the hub at joint 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="kg" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="hub[2].mass" valueReference="35" description="Mass of the hub at joint 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0" unit="kg" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="hub[1].inertia" valueReference="36" description="Rotor inertia of the hub at joint 1, turning with link 1 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" unit="kg.m2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="hub[2].inertia" valueReference="37" description="Rotor inertia of the hub at joint 2, turning with link 2 (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" unit="kg.m2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="payload.mass" valueReference="38" description="Payload mass at the last tip (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" unit="kg" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="payload.inertia" valueReference="39" description="Payload inertia about its centre, at the last tip (the controller&apos;s nominal model)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0005" unit="kg.m2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gravity" valueReference="40" description="Gravitational acceleration in the plane of the arm (the controller&apos;s nominal model) (0: a horizontal arm)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m/s2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gravityDirection" valueReference="41" description="Direction of gravity in the base frame, from its x axis (the controller&apos;s nominal model) (-90 deg: a vertical plane, y up)" causality="parameter" variability="fixed" initial="exact">
      <Real start="-1.5707963267948966" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].geometricStiffening" valueReference="42" description="Whether link 1&apos;s bending stiffens as it spins (the controller&apos;s nominal model): the foreshortening term of the axial displacement (docs/model-notes.md)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].geometricStiffening" valueReference="43" description="Whether link 2&apos;s bending stiffens as it spins (the controller&apos;s nominal model): the foreshortening term of the axial displacement (docs/model-notes.md)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="samplePeriod" valueReference="44" description="Sample period of the law: 0 = continuous (the outputs follow the inputs at once); T &gt; 0 = a digital controller, its inputs sampled at multiples of T and its outputs held in between (time events in Model Exchange)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="s" min="0.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="19" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="20" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="19"/>
      <Unknown index="20"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
