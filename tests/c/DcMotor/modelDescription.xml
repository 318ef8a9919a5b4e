<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DcMotor" guid="{5d1c2a40-7e0b-4f5e-9c1a-dc0000c0ffee}" description="The DC motor of examples/dc-motor in C: the per-call baseline of flexarm bench" generationTool="hand-written C (tests/c/DcMotor)" version="0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="DcMotor" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="A/s">
      <BaseUnit s="-1" A="1"/>
    </Unit>
    <Unit name="H">
      <BaseUnit kg="1" m="2" s="-2" A="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m/A">
      <BaseUnit kg="1" m="2" s="-2" A="-1"/>
    </Unit>
    <Unit name="Ohm">
      <BaseUnit kg="1" m="2" s="-3" A="-2"/>
    </Unit>
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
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
    <ScalarVariable name="voltage" valueReference="0" description="Terminal voltage of the motor" causality="input" variability="continuous">
      <Real start="0.0" unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="shaft.rate" valueReference="1" description="Rate of the load shaft, after the gearbox (wire the joint rate)" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="current" valueReference="2" description="Armature current; its start value is the initial state" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="shaft.torque" valueReference="3" description="Torque on the load shaft (wire it to the joint torque)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="R" valueReference="4" description="Armature resistance" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0" unit="Ohm" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="L" valueReference="5" description="Armature inductance" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.01" unit="H" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="6" description="Torque constant (= back-EMF constant)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.05" unit="N.m/A" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="gear.ratio" valueReference="7" description="Gear ratio n: motor rate / shaft rate" causality="parameter" variability="fixed" initial="exact">
      <Real start="10.0" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="gear.efficiency" valueReference="8" description="Gearbox efficiency" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.9" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="currentLimit" valueReference="9" description="Driver current limit (|torque-producing current| &lt;= limit)" causality="parameter" variability="tunable" initial="exact">
      <Real start="2.0" unit="A" min="2.2250738585072014e-308"/>
    </ScalarVariable>
    <ScalarVariable name="der(current)" valueReference="10" description="Rate of change of the armature current" causality="local" variability="continuous" initial="calculated">
      <Real unit="A/s" derivative="3"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="3" dependenciesKind="constant"/>
      <Unknown index="4" dependencies="3" dependenciesKind="dependent"/>
    </Outputs>
    <Derivatives>
      <Unknown index="11" dependencies="1 2 3" dependenciesKind="dependent dependent dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="4"/>
      <Unknown index="11"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
