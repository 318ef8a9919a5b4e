<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DeLucaSicilianoArm" guid="{ee193b0f-4e15-5d3a-920d-d5da5d45c7e4}" description="Two-link planar arm with two flexible links, two clamped-mass assumed modes each (De Luca &amp; Siciliano, J. Guidance Control and Dynamics 16(6), 1993, Section IV)" generationTool="flexarm 0.1.0" version="0.1.0" variableNamingConvention="structured" numberOfEventIndicators="4">
  <ModelExchange modelIdentifier="DeLucaSicilianoArm" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="DeLucaSicilianoArm" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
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
  <DefaultExperiment startTime="0.0" stopTime="8.0" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="joint[1].torque" valueReference="0" description="Torque of the motor at joint 1, held over each step" causality="input" variability="continuous">
      <Real start="0.0" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].torque" valueReference="1" description="Torque of the motor at joint 2, held over each step" causality="input" variability="continuous">
      <Real start="0.0" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].angle" valueReference="2" description="Angle of joint 1; its start value is the initial state" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].angle" valueReference="3" description="Angle of joint 2; its start value is the initial state" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].rate" valueReference="4" description="Angular rate of joint 1; its start value is the initial state" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].rate" valueReference="5" description="Angular rate of joint 2; its start value is the initial state" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].mode[1].q" valueReference="6" description="Modal coordinate 1 of link 1 (shape normalised to the link mass)" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].mode[2].q" valueReference="7" description="Modal coordinate 2 of link 1 (shape normalised to the link mass)" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].mode[1].rate" valueReference="8" description="Rate of modal coordinate 1 of link 1" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].mode[2].rate" valueReference="9" description="Rate of modal coordinate 2 of link 1" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].mode[1].q" valueReference="10" description="Modal coordinate 1 of link 2 (shape normalised to the link mass)" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].mode[2].q" valueReference="11" description="Modal coordinate 2 of link 2 (shape normalised to the link mass)" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].mode[1].rate" valueReference="12" description="Rate of modal coordinate 1 of link 2" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].mode[2].rate" valueReference="13" description="Rate of modal coordinate 2 of link 2" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].tip.x" valueReference="14" description="x of the tip of link 1 in the base frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].tip.y" valueReference="15" description="y of the tip of link 1 in the base frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].tip.deflection" valueReference="16" description="Tip deflection w(L) of link 1 in its own frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].tip.deflectionRate" valueReference="17" description="Rate of the tip deflection of link 1: the tip velocity relative to the link&apos;s base frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].tip.x" valueReference="18" description="x of the tip of link 2 in the base frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].tip.y" valueReference="19" description="y of the tip of link 2 in the base frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].tip.deflection" valueReference="20" description="Tip deflection w(L) of link 2 in its own frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].tip.deflectionRate" valueReference="21" description="Rate of the tip deflection of link 2: the tip velocity relative to the link&apos;s base frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="tip.acceleration.tangential" valueReference="22" description="Acceleration of the last tip along the tip tangent, less gravity&apos;s component: what an accelerometer there reads" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="tip.acceleration.normal" valueReference="23" description="Acceleration of the last tip normal to the tip tangent, less gravity&apos;s component" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="energy.kinetic" valueReference="24" description="Kinetic energy of the arm" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="energy.potential" valueReference="25" description="Potential energy: elastic energy of the links plus, with gravity, the gravitational energy (zero with every mass at the base)" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].length" valueReference="26" description="Length of link 1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" unit="m" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].massPerLength" valueReference="27" description="Mass per unit length of link 1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.2" unit="kg/m" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].EI" valueReference="28" description="Flexural rigidity of link 1" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0" unit="N.m2" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].dampingFactor" valueReference="29" description="Modal damping of link 1: D_jj = dampingFactor * sqrt(K_jj)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].modeShapes" valueReference="30" description="Assumed modes of link 1: 1 = clamped-free, 2 = clamped-mass (tip loaded by everything distal)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="2" min="1" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].length" valueReference="31" description="Length of link 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" unit="m" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].massPerLength" valueReference="32" description="Mass per unit length of link 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.2" unit="kg/m" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].EI" valueReference="33" description="Flexural rigidity of link 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0" unit="N.m2" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].dampingFactor" valueReference="34" description="Modal damping of link 2: D_jj = dampingFactor * sqrt(K_jj)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].modeShapes" valueReference="35" description="Assumed modes of link 2: 1 = clamped-free, 2 = clamped-mass (tip loaded by everything distal)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="2" min="1" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="hub[1].mass" valueReference="36" description="Mass of the hub at joint 1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="kg" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="hub[2].mass" valueReference="37" description="Mass of the hub at joint 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0" unit="kg" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="hub[1].inertia" valueReference="38" description="Rotor inertia of the hub at joint 1, turning with link 1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" unit="kg.m2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="hub[2].inertia" valueReference="39" description="Rotor inertia of the hub at joint 2, turning with link 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" unit="kg.m2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="payload.mass" valueReference="40" description="Payload mass at the last tip" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" unit="kg" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="payload.inertia" valueReference="41" description="Payload inertia about its centre, at the last tip" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0005" unit="kg.m2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="solver.maxStep" valueReference="42" description="Largest integrator step inside fmi2DoStep" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.001" unit="s" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="solver.tolerance" valueReference="43" description="Relative and absolute error tolerance of the adaptive integrator" causality="parameter" variability="tunable" initial="exact">
      <Real start="1e-6" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="solver.method" valueReference="44" description="Integrator: 1 = RK4 with fixed sub-steps of solver.maxStep, 2 = adaptive Dormand-Prince 5(4), 3 = adaptive L-stable Rosenbrock ROS2 and 4 = RODAS3 (third order) for stiff arms, both with the exact Jacobian" causality="parameter" variability="tunable" initial="exact">
      <Integer start="1" min="1" max="4"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].mode[1].frequency" valueReference="45" description="Natural frequency of mode 1 of link 1 (clamped at its base)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].mode[2].frequency" valueReference="46" description="Natural frequency of mode 2 of link 1 (clamped at its base)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].mode[1].frequency" valueReference="47" description="Natural frequency of mode 1 of link 2 (clamped at its base)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].mode[2].frequency" valueReference="48" description="Natural frequency of mode 2 of link 2 (clamped at its base)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <ScalarVariable name="der(joint[1].angle)" valueReference="49" description="Time derivative of joint[1].angle" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s" derivative="3"/>
    </ScalarVariable>
    <ScalarVariable name="der(joint[2].angle)" valueReference="50" description="Time derivative of joint[2].angle" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s" derivative="4"/>
    </ScalarVariable>
    <ScalarVariable name="der(link[1].mode[1].q)" valueReference="51" description="Time derivative of link[1].mode[1].q" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="7"/>
    </ScalarVariable>
    <ScalarVariable name="der(link[1].mode[2].q)" valueReference="52" description="Time derivative of link[1].mode[2].q" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="8"/>
    </ScalarVariable>
    <ScalarVariable name="der(link[2].mode[1].q)" valueReference="53" description="Time derivative of link[2].mode[1].q" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="11"/>
    </ScalarVariable>
    <ScalarVariable name="der(link[2].mode[2].q)" valueReference="54" description="Time derivative of link[2].mode[2].q" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="12"/>
    </ScalarVariable>
    <ScalarVariable name="der(joint[1].rate)" valueReference="55" description="Time derivative of joint[1].rate" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" displayUnit="deg/s2" derivative="5"/>
    </ScalarVariable>
    <ScalarVariable name="der(joint[2].rate)" valueReference="56" description="Time derivative of joint[2].rate" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" displayUnit="deg/s2" derivative="6"/>
    </ScalarVariable>
    <ScalarVariable name="der(link[1].mode[1].rate)" valueReference="57" description="Time derivative of link[1].mode[1].rate" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="9"/>
    </ScalarVariable>
    <ScalarVariable name="der(link[1].mode[2].rate)" valueReference="58" description="Time derivative of link[1].mode[2].rate" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="10"/>
    </ScalarVariable>
    <ScalarVariable name="der(link[2].mode[1].rate)" valueReference="59" description="Time derivative of link[2].mode[1].rate" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="13"/>
    </ScalarVariable>
    <ScalarVariable name="der(link[2].mode[2].rate)" valueReference="60" description="Time derivative of link[2].mode[2].rate" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="14"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].viscousFriction" valueReference="61" description="Viscous friction b of joint 1: torque -b theta&apos;" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="N.m.s/rad" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].coulombFriction" valueReference="62" description="Coulomb friction F_c of joint 1: torque -F_c tanh(theta&apos; / frictionVelocity)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="N.m" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].frictionVelocity" valueReference="63" description="Rate scale v_s of joint 1&apos;s smoothed Coulomb friction (tanh)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.001" unit="rad/s" displayUnit="deg/s" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].viscousFriction" valueReference="64" description="Viscous friction b of joint 2: torque -b theta&apos;" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="N.m.s/rad" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].coulombFriction" valueReference="65" description="Coulomb friction F_c of joint 2: torque -F_c tanh(theta&apos; / frictionVelocity)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="N.m" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].frictionVelocity" valueReference="66" description="Rate scale v_s of joint 2&apos;s smoothed Coulomb friction (tanh)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.001" unit="rad/s" displayUnit="deg/s" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="gravity" valueReference="67" description="Gravitational acceleration in the plane of the arm (0: a horizontal arm)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m/s2" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gravityDirection" valueReference="68" description="Direction of gravity in the base frame, from its x axis (-90 deg: a vertical plane, y up)" causality="parameter" variability="fixed" initial="exact">
      <Real start="-1.5707963267948966" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="link[1].root.bendingMoment" valueReference="69" description="Bending moment EI w&apos;&apos;(0) at the clamp of link 1, as a strain gauge there measures (positive when the link bends towards its frame&apos;s +y)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].root.bendingMoment" valueReference="70" description="Bending moment EI w&apos;&apos;(0) at the clamp of link 2, as a strain gauge there measures (positive when the link bends towards its frame&apos;s +y)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].limit.enabled" valueReference="71" description="Whether joint 1 has end stops" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].limit.lower" valueReference="72" description="Lower end stop of joint 1 (when enabled)" causality="parameter" variability="fixed" initial="exact">
      <Real start="-3.141592653589793" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].limit.upper" valueReference="73" description="Upper end stop of joint 1 (when enabled)" causality="parameter" variability="fixed" initial="exact">
      <Real start="3.141592653589793" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].limit.restitution" valueReference="74" description="Coefficient of restitution of joint 1&apos;s end stops: the rate after an impact is minus this times the rate before" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].limit.enabled" valueReference="75" description="Whether joint 2 has end stops" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].limit.lower" valueReference="76" description="Lower end stop of joint 2 (when enabled)" causality="parameter" variability="fixed" initial="exact">
      <Real start="-3.141592653589793" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].limit.upper" valueReference="77" description="Upper end stop of joint 2 (when enabled)" causality="parameter" variability="fixed" initial="exact">
      <Real start="3.141592653589793" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].limit.restitution" valueReference="78" description="Coefficient of restitution of joint 2&apos;s end stops: the rate after an impact is minus this times the rate before" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].limit.lowerEvent" valueReference="79" description="Event indicator of joint 1&apos;s lower stop: the distance to it, or while resting on it the contact torque" causality="local" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].limit.upperEvent" valueReference="80" description="Event indicator of joint 1&apos;s upper stop: the distance to it, or while resting on it minus the contact torque" causality="local" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].limit.lowerEvent" valueReference="81" description="Event indicator of joint 2&apos;s lower stop: the distance to it, or while resting on it the contact torque" causality="local" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].limit.upperEvent" valueReference="82" description="Event indicator of joint 2&apos;s upper stop: the distance to it, or while resting on it minus the contact torque" causality="local" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="link[1].geometricStiffening" valueReference="83" description="Whether link 1&apos;s bending stiffens as it spins: the foreshortening term of the axial displacement (docs/model-notes.md)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="link[2].geometricStiffening" valueReference="84" description="Whether link 2&apos;s bending stiffens as it spins: the foreshortening term of the axial displacement (docs/model-notes.md)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="validity.warningStatus" valueReference="85" description="Whether a tip deflection beyond the model&apos;s range of validity also makes the call return the Warning status (fmi2Warning / fmi3Warning); by default it is logged with status Warning (category logStatusWarning) and the call returns OK, since many importers stop at any status but OK" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="3" dependenciesKind="constant"/>
      <Unknown index="4" dependencies="4" dependenciesKind="constant"/>
      <Unknown index="5" dependencies="5" dependenciesKind="constant"/>
      <Unknown index="6" dependencies="6" dependenciesKind="constant"/>
      <Unknown index="7" dependencies="7" dependenciesKind="constant"/>
      <Unknown index="8" dependencies="8" dependenciesKind="constant"/>
      <Unknown index="9" dependencies="9" dependenciesKind="constant"/>
      <Unknown index="10" dependencies="10" dependenciesKind="constant"/>
      <Unknown index="11" dependencies="11" dependenciesKind="constant"/>
      <Unknown index="12" dependencies="12" dependenciesKind="constant"/>
      <Unknown index="13" dependencies="13" dependenciesKind="constant"/>
      <Unknown index="14" dependencies="14" dependenciesKind="constant"/>
      <Unknown index="15" dependencies="3 7 8" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="16" dependencies="3 7 8" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="17" dependencies="7 8" dependenciesKind="dependent dependent"/>
      <Unknown index="18" dependencies="9 10" dependenciesKind="dependent dependent"/>
      <Unknown index="19" dependencies="3 4 7 8 11 12" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="20" dependencies="3 4 7 8 11 12" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="21" dependencies="11 12" dependenciesKind="dependent dependent"/>
      <Unknown index="22" dependencies="13 14" dependenciesKind="dependent dependent"/>
      <Unknown index="23" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="24" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="25" dependencies="4 5 6 7 8 9 10 11 12 13 14" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="26" dependencies="3 4 7 8 11 12" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="70" dependencies="7 8" dependenciesKind="dependent dependent"/>
      <Unknown index="71" dependencies="11 12" dependenciesKind="dependent dependent"/>
    </Outputs>
    <Derivatives>
      <Unknown index="50" dependencies="5" dependenciesKind="constant"/>
      <Unknown index="51" dependencies="6" dependenciesKind="constant"/>
      <Unknown index="52" dependencies="9" dependenciesKind="constant"/>
      <Unknown index="53" dependencies="10" dependenciesKind="constant"/>
      <Unknown index="54" dependencies="13" dependenciesKind="constant"/>
      <Unknown index="55" dependencies="14" dependenciesKind="constant"/>
      <Unknown index="56" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="57" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="58" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="59" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="60" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="61" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
