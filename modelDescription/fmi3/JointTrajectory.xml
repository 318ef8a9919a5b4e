<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="JointTrajectory" instantiationToken="{cb0f098a-f592-553b-82f4-f9a819f07829}" description="Rest-to-rest joint reference: De Luca &amp; Siciliano Eq. 38 (profile 1) or the quintic polynomial of Khorrami &amp; Zheng (profile 2); desired angle, rate and acceleration per joint" generationTool="flexarm 0.1.0" version="0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="JointTrajectory" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" needsCompletedIntegratorStep="false"/>
  <CoSimulation modelIdentifier="JointTrajectory" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" hasEventMode="false"/>
  <UnitDefinitions>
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
    <Float64 name="time" valueReference="13" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="joint[1].angle" valueReference="0" description="Desired angle of joint 1" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="joint[2].angle" valueReference="1" description="Desired angle of joint 2" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="joint[1].rate" valueReference="2" description="Desired rate of joint 1" causality="output" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="joint[2].rate" valueReference="3" description="Desired rate of joint 2" causality="output" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="joint[1].acceleration" valueReference="4" description="Desired acceleration of joint 1" causality="output" variability="continuous" initial="calculated" unit="rad/s2" displayUnit="deg/s2"/>
    <Float64 name="joint[2].acceleration" valueReference="5" description="Desired acceleration of joint 2" causality="output" variability="continuous" initial="calculated" unit="rad/s2" displayUnit="deg/s2"/>
    <Int32 name="profile" valueReference="6" description="1 = De Luca &amp; Siciliano Eq. 38 (cycloidal), 2 = fifth-degree polynomial (Khorrami &amp; Zheng)" causality="parameter" variability="fixed" initial="exact" start="1" min="1" max="2"/>
    <Float64 name="joint[1].start" valueReference="7" description="Start angle of joint 1" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="rad" displayUnit="deg"/>
    <Float64 name="joint[2].start" valueReference="8" description="Start angle of joint 2" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="rad" displayUnit="deg"/>
    <Float64 name="joint[1].end" valueReference="9" description="End angle of joint 1" causality="parameter" variability="fixed" initial="exact" start="0.7853981633974483" unit="rad" displayUnit="deg"/>
    <Float64 name="joint[2].end" valueReference="10" description="End angle of joint 2" causality="parameter" variability="fixed" initial="exact" start="0.7853981633974483" unit="rad" displayUnit="deg"/>
    <Float64 name="startTime" valueReference="11" description="Time the motion starts" causality="parameter" variability="fixed" initial="exact" start="0.0" unit="s"/>
    <Float64 name="travelTime" valueReference="12" description="Travel time T" causality="parameter" variability="fixed" initial="exact" start="8.0" unit="s" min="2.2250738585072014e-308"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="0" dependencies=""/>
    <Output valueReference="1" dependencies=""/>
    <Output valueReference="2" dependencies=""/>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="5" dependencies=""/>
    <InitialUnknown valueReference="0"/>
    <InitialUnknown valueReference="1"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
  </ModelStructure>
</fmiModelDescription>
