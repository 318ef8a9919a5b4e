<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="JointTrajectory" guid="{cb0f098a-f592-553b-82f4-f9a819f07829}" description="Rest-to-rest joint reference: De Luca &amp; Siciliano Eq. 38 (profile 1) or the quintic polynomial of Khorrami &amp; Zheng (profile 2); desired angle, rate and acceleration per joint" generationTool="flexarm 0.1.0" version="0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="JointTrajectory" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="JointTrajectory" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
    <ScalarVariable name="joint[1].angle" valueReference="0" description="Desired angle of joint 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].angle" valueReference="1" description="Desired angle of joint 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].rate" valueReference="2" description="Desired rate of joint 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].rate" valueReference="3" description="Desired rate of joint 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].acceleration" valueReference="4" description="Desired acceleration of joint 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2" displayUnit="deg/s2"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].acceleration" valueReference="5" description="Desired acceleration of joint 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2" displayUnit="deg/s2"/>
    </ScalarVariable>
    <ScalarVariable name="profile" valueReference="6" description="1 = De Luca &amp; Siciliano Eq. 38 (cycloidal), 2 = fifth-degree polynomial (Khorrami &amp; Zheng)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="1" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].start" valueReference="7" description="Start angle of joint 1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].start" valueReference="8" description="Start angle of joint 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[1].end" valueReference="9" description="End angle of joint 1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.7853981633974483" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="joint[2].end" valueReference="10" description="End angle of joint 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.7853981633974483" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="startTime" valueReference="11" description="Time the motion starts" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="travelTime" valueReference="12" description="Travel time T" causality="parameter" variability="fixed" initial="exact">
      <Real start="8.0" unit="s" min="2.2250738585072014e-308"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1"/>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
