<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="KhorramiZhengArm" instantiationToken="{9cb89bc1-7318-55a4-b5d9-5cfb3a6a857f}" description="Two-link planar rigid-flexible arm: rigid first link, flexible forearm with two clamped-free modes as in Eq. 19 (Khorrami &amp; Zheng, ASME J. Dyn. Sys. Meas. Control 114, 1992)" generationTool="flexarm 0.1.0" version="0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="KhorramiZhengArm" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" needsCompletedIntegratorStep="false"/>
  <CoSimulation modelIdentifier="KhorramiZhengArm" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" hasEventMode="false"/>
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
  <DefaultExperiment startTime="0.0" stopTime="3.0" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="69" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="joint[1].torque" valueReference="0" description="Torque of the motor at joint 1, held over each step" causality="input" variability="continuous" start="0.0" unit="N.m"/>
    <Float64 name="joint[2].torque" valueReference="1" description="Torque of the motor at joint 2, held over each step" causality="input" variability="continuous" start="0.0" unit="N.m"/>
    <Float64 name="joint[1].angle" valueReference="2" description="Angle of joint 1; its start value is the initial state" causality="output" variability="continuous" initial="exact" start="0.0" unit="rad" displayUnit="deg"/>
    <Float64 name="joint[2].angle" valueReference="3" description="Angle of joint 2; its start value is the initial state" causality="output" variability="continuous" initial="exact" start="0.0" unit="rad" displayUnit="deg"/>
    <Float64 name="joint[1].rate" valueReference="4" description="Angular rate of joint 1; its start value is the initial state" causality="output" variability="continuous" initial="exact" start="0.0" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="joint[2].rate" valueReference="5" description="Angular rate of joint 2; its start value is the initial state" causality="output" variability="continuous" initial="exact" start="0.0" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="link[2].mode[1].q" valueReference="6" description="Modal coordinate 1 of link 2 (shape normalised to the link mass)" causality="output" variability="continuous" initial="exact" start="0.0" unit="m"/>
    <Float64 name="link[2].mode[2].q" valueReference="7" description="Modal coordinate 2 of link 2 (shape normalised to the link mass)" causality="output" variability="continuous" initial="exact" start="0.0" unit="m"/>
    <Float64 name="link[2].mode[1].rate" valueReference="8" description="Rate of modal coordinate 1 of link 2" causality="output" variability="continuous" initial="exact" start="0.0" unit="m/s"/>
    <Float64 name="link[2].mode[2].rate" valueReference="9" description="Rate of modal coordinate 2 of link 2" causality="output" variability="continuous" initial="exact" start="0.0" unit="m/s"/>
    <Float64 name="link[1].tip.x" valueReference="10" description="x of the tip of link 1 in the base frame" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="link[1].tip.y" valueReference="11" description="y of the tip of link 1 in the base frame" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="link[2].tip.x" valueReference="12" description="x of the tip of link 2 in the base frame" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="link[2].tip.y" valueReference="13" description="y of the tip of link 2 in the base frame" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="link[2].tip.deflection" valueReference="14" description="Tip deflection w(L) of link 2 in its own frame" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="link[2].tip.deflectionRate" valueReference="15" description="Rate of the tip deflection of link 2: the tip velocity relative to the link&apos;s base frame" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="tip.acceleration.tangential" valueReference="16" description="Acceleration of the last tip along the tip tangent, less gravity&apos;s component: what an accelerometer there reads" causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Float64 name="tip.acceleration.normal" valueReference="17" description="Acceleration of the last tip normal to the tip tangent, less gravity&apos;s component" causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Float64 name="energy.kinetic" valueReference="18" description="Kinetic energy of the arm" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="energy.potential" valueReference="19" description="Potential energy: elastic energy of the links plus, with gravity, the gravitational energy (zero with every mass at the base)" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="link[1].length" valueReference="20" description="Length of link 1" causality="parameter" variability="fixed" initial="exact" start="0.6" unit="m" min="2.2250738585072014e-308"/>
    <Float64 name="link[1].massPerLength" valueReference="21" description="Mass per unit length of link 1" causality="parameter" variability="fixed" initial="exact" start="1.8333333333333333" unit="kg/m" min="2.2250738585072014e-308"/>
    <Float64 name="link[2].length" valueReference="22" description="Length of link 2" causality="parameter" variability="fixed" initial="exact" start="1.0" unit="m" min="2.2250738585072014e-308"/>
    <Float64 name="link[2].massPerLength" valueReference="23" description="Mass per unit length of link 2" causality="parameter" variability="fixed" initial="exact" start="0.15" unit="kg/m" min="2.2250738585072014e-308"/>
    <Float64 name="link[2].EI" valueReference="24" description="Flexural rigidity of link 2" causality="parameter" variability="fixed" initial="exact" start="1.0" unit="N.m2" min="2.2250738585072014e-308"/>
    <Float64 name="link[2].dampingFactor" valueReference="25" description="Modal damping of link 2: D_jj = dampingFactor * sqrt(K_jj)" causality="parameter" variability="fixed" initial="exact" start="0.0" min="0.0"/>
    <Int32 name="link[2].modeShapes" valueReference="26" description="Assumed modes of link 2: 1 = clamped-free, 2 = clamped-mass (tip loaded by everything distal)" causality="parameter" variability="fixed" initial="exact" start="1" min="1" max="2"/>
    <Float64 name="hub[1].mass" valueReference="27" description="Mass of the hub at joint 1" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="kg" min="0.0"/>
    <Float64 name="hub[2].mass" valueReference="28" description="Mass of the hub at joint 2" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="kg" min="0.0"/>
    <Float64 name="hub[1].inertia" valueReference="29" description="Rotor inertia of the hub at joint 1, turning with link 1" causality="parameter" variability="fixed" initial="exact" start="0.847386" unit="kg.m2" min="0.0"/>
    <Float64 name="hub[2].inertia" valueReference="30" description="Rotor inertia of the hub at joint 2, turning with link 2" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="kg.m2" min="0.0"/>
    <Float64 name="payload.mass" valueReference="31" description="Payload mass at the last tip" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="kg" min="0.0"/>
    <Float64 name="payload.inertia" valueReference="32" description="Payload inertia about its centre, at the last tip" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="kg.m2" min="0.0"/>
    <Float64 name="solver.maxStep" valueReference="33" description="Largest integrator step inside fmi2DoStep" causality="parameter" variability="tunable" initial="exact" start="0.001" unit="s" min="2.2250738585072014e-308"/>
    <Float64 name="solver.tolerance" valueReference="34" description="Relative and absolute error tolerance of the adaptive integrator" causality="parameter" variability="tunable" initial="exact" start="1e-6" min="2.2250738585072014e-308"/>
    <Int32 name="solver.method" valueReference="35" description="Integrator: 1 = RK4 with fixed sub-steps of solver.maxStep, 2 = adaptive Dormand-Prince 5(4), 3 = adaptive L-stable Rosenbrock ROS2 and 4 = RODAS3 (third order) for stiff arms, both with the exact Jacobian" causality="parameter" variability="tunable" initial="exact" start="1" min="1" max="4"/>
    <Float64 name="link[2].mode[1].frequency" valueReference="36" description="Natural frequency of mode 1 of link 2 (clamped at its base)" causality="calculatedParameter" variability="fixed" initial="calculated" unit="Hz"/>
    <Float64 name="link[2].mode[2].frequency" valueReference="37" description="Natural frequency of mode 2 of link 2 (clamped at its base)" causality="calculatedParameter" variability="fixed" initial="calculated" unit="Hz"/>
    <Float64 name="der(joint[1].angle)" valueReference="38" description="Time derivative of joint[1].angle" causality="local" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s" derivative="2"/>
    <Float64 name="der(joint[2].angle)" valueReference="39" description="Time derivative of joint[2].angle" causality="local" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s" derivative="3"/>
    <Float64 name="der(link[2].mode[1].q)" valueReference="40" description="Time derivative of link[2].mode[1].q" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="6"/>
    <Float64 name="der(link[2].mode[2].q)" valueReference="41" description="Time derivative of link[2].mode[2].q" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="7"/>
    <Float64 name="der(joint[1].rate)" valueReference="42" description="Time derivative of joint[1].rate" causality="local" variability="continuous" initial="calculated" unit="rad/s2" displayUnit="deg/s2" derivative="4"/>
    <Float64 name="der(joint[2].rate)" valueReference="43" description="Time derivative of joint[2].rate" causality="local" variability="continuous" initial="calculated" unit="rad/s2" displayUnit="deg/s2" derivative="5"/>
    <Float64 name="der(link[2].mode[1].rate)" valueReference="44" description="Time derivative of link[2].mode[1].rate" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="8"/>
    <Float64 name="der(link[2].mode[2].rate)" valueReference="45" description="Time derivative of link[2].mode[2].rate" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="9"/>
    <Float64 name="joint[1].viscousFriction" valueReference="46" description="Viscous friction b of joint 1: torque -b theta&apos;" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="N.m.s/rad" min="0.0"/>
    <Float64 name="joint[1].coulombFriction" valueReference="47" description="Coulomb friction F_c of joint 1: torque -F_c tanh(theta&apos; / frictionVelocity)" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="N.m" min="0.0"/>
    <Float64 name="joint[1].frictionVelocity" valueReference="48" description="Rate scale v_s of joint 1&apos;s smoothed Coulomb friction (tanh)" causality="parameter" variability="fixed" initial="exact" start="0.001" unit="rad/s" displayUnit="deg/s" min="2.2250738585072014e-308"/>
    <Float64 name="joint[2].viscousFriction" valueReference="49" description="Viscous friction b of joint 2: torque -b theta&apos;" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="N.m.s/rad" min="0.0"/>
    <Float64 name="joint[2].coulombFriction" valueReference="50" description="Coulomb friction F_c of joint 2: torque -F_c tanh(theta&apos; / frictionVelocity)" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="N.m" min="0.0"/>
    <Float64 name="joint[2].frictionVelocity" valueReference="51" description="Rate scale v_s of joint 2&apos;s smoothed Coulomb friction (tanh)" causality="parameter" variability="fixed" initial="exact" start="0.001" unit="rad/s" displayUnit="deg/s" min="2.2250738585072014e-308"/>
    <Float64 name="gravity" valueReference="52" description="Gravitational acceleration in the plane of the arm (0: a horizontal arm)" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="m/s2" min="0.0"/>
    <Float64 name="gravityDirection" valueReference="53" description="Direction of gravity in the base frame, from its x axis (-90 deg: a vertical plane, y up)" causality="parameter" variability="fixed" initial="exact" start="-1.5707963267948966" unit="rad" displayUnit="deg"/>
    <Float64 name="link[2].root.bendingMoment" valueReference="54" description="Bending moment EI w&apos;&apos;(0) at the clamp of link 2, as a strain gauge there measures (positive when the link bends towards its frame&apos;s +y)" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Boolean name="joint[1].limit.enabled" valueReference="55" description="Whether joint 1 has end stops" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="joint[1].limit.lower" valueReference="56" description="Lower end stop of joint 1 (when enabled)" causality="parameter" variability="fixed" initial="exact" start="-3.141592653589793" unit="rad" displayUnit="deg"/>
    <Float64 name="joint[1].limit.upper" valueReference="57" description="Upper end stop of joint 1 (when enabled)" causality="parameter" variability="fixed" initial="exact" start="3.141592653589793" unit="rad" displayUnit="deg"/>
    <Float64 name="joint[1].limit.restitution" valueReference="58" description="Coefficient of restitution of joint 1&apos;s end stops: the rate after an impact is minus this times the rate before" causality="parameter" variability="fixed" initial="exact" start="0.5" min="0.0" max="1.0"/>
    <Boolean name="joint[2].limit.enabled" valueReference="59" description="Whether joint 2 has end stops" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="joint[2].limit.lower" valueReference="60" description="Lower end stop of joint 2 (when enabled)" causality="parameter" variability="fixed" initial="exact" start="-3.141592653589793" unit="rad" displayUnit="deg"/>
    <Float64 name="joint[2].limit.upper" valueReference="61" description="Upper end stop of joint 2 (when enabled)" causality="parameter" variability="fixed" initial="exact" start="3.141592653589793" unit="rad" displayUnit="deg"/>
    <Float64 name="joint[2].limit.restitution" valueReference="62" description="Coefficient of restitution of joint 2&apos;s end stops: the rate after an impact is minus this times the rate before" causality="parameter" variability="fixed" initial="exact" start="0.5" min="0.0" max="1.0"/>
    <Float64 name="joint[1].limit.lowerEvent" valueReference="63" description="Event indicator of joint 1&apos;s lower stop: the distance to it, or while resting on it the contact torque" causality="local" variability="continuous" initial="calculated"/>
    <Float64 name="joint[1].limit.upperEvent" valueReference="64" description="Event indicator of joint 1&apos;s upper stop: the distance to it, or while resting on it minus the contact torque" causality="local" variability="continuous" initial="calculated"/>
    <Float64 name="joint[2].limit.lowerEvent" valueReference="65" description="Event indicator of joint 2&apos;s lower stop: the distance to it, or while resting on it the contact torque" causality="local" variability="continuous" initial="calculated"/>
    <Float64 name="joint[2].limit.upperEvent" valueReference="66" description="Event indicator of joint 2&apos;s upper stop: the distance to it, or while resting on it minus the contact torque" causality="local" variability="continuous" initial="calculated"/>
    <Boolean name="link[2].geometricStiffening" valueReference="67" description="Whether link 2&apos;s bending stiffens as it spins: the foreshortening term of the axial displacement (docs/model-notes.md)" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Boolean name="validity.warningStatus" valueReference="68" description="Whether a tip deflection beyond the model&apos;s range of validity also makes the call return the Warning status (fmi2Warning / fmi3Warning); by default it is logged with status Warning (category logStatusWarning) and the call returns OK, since many importers stop at any status but OK" causality="parameter" variability="fixed" initial="exact" start="false"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies="2" dependenciesKind="constant"/>
    <Output valueReference="3" dependencies="3" dependenciesKind="constant"/>
    <Output valueReference="4" dependencies="4" dependenciesKind="constant"/>
    <Output valueReference="5" dependencies="5" dependenciesKind="constant"/>
    <Output valueReference="6" dependencies="6" dependenciesKind="constant"/>
    <Output valueReference="7" dependencies="7" dependenciesKind="constant"/>
    <Output valueReference="8" dependencies="8" dependenciesKind="constant"/>
    <Output valueReference="9" dependencies="9" dependenciesKind="constant"/>
    <Output valueReference="10" dependencies="2" dependenciesKind="dependent"/>
    <Output valueReference="11" dependencies="2" dependenciesKind="dependent"/>
    <Output valueReference="12" dependencies="2 3 6 7" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="13" dependencies="2 3 6 7" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="14" dependencies="6 7" dependenciesKind="dependent dependent"/>
    <Output valueReference="15" dependencies="8 9" dependenciesKind="dependent dependent"/>
    <Output valueReference="16" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="17" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="18" dependencies="3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="19" dependencies="2 3 6 7" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="54" dependencies="6 7" dependenciesKind="dependent dependent"/>
    <ContinuousStateDerivative valueReference="38" dependencies="4" dependenciesKind="constant"/>
    <ContinuousStateDerivative valueReference="39" dependencies="5" dependenciesKind="constant"/>
    <ContinuousStateDerivative valueReference="40" dependencies="8" dependenciesKind="constant"/>
    <ContinuousStateDerivative valueReference="41" dependencies="9" dependenciesKind="constant"/>
    <ContinuousStateDerivative valueReference="42" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="43" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="44" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="45" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="15"/>
    <InitialUnknown valueReference="16"/>
    <InitialUnknown valueReference="17"/>
    <InitialUnknown valueReference="18"/>
    <InitialUnknown valueReference="19"/>
    <InitialUnknown valueReference="36"/>
    <InitialUnknown valueReference="37"/>
    <InitialUnknown valueReference="38"/>
    <InitialUnknown valueReference="39"/>
    <InitialUnknown valueReference="40"/>
    <InitialUnknown valueReference="41"/>
    <InitialUnknown valueReference="42"/>
    <InitialUnknown valueReference="43"/>
    <InitialUnknown valueReference="44"/>
    <InitialUnknown valueReference="45"/>
    <InitialUnknown valueReference="54"/>
    <EventIndicator valueReference="63"/>
    <EventIndicator valueReference="64"/>
    <EventIndicator valueReference="65"/>
    <EventIndicator valueReference="66"/>
  </ModelStructure>
</fmiModelDescription>
