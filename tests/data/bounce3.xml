<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="bounce3" instantiationToken="{bounce3-0001}"
  generationTool="hand-written C" description="A bouncing ball with an array state, every FMI 3.0 type and faults on demand">
  <ModelExchange modelIdentifier="bounce3" canGetAndSetFMUState="true" canSerializeFMUState="true"
    needsCompletedIntegratorStep="false" providesDirectionalDerivatives="true"/>
  <CoSimulation modelIdentifier="bounce3" canGetAndSetFMUState="true" canSerializeFMUState="true"
    canHandleVariableCommunicationStepSize="@VARIABLE_STEP@" hasEventMode="true"
    mightReturnEarlyFromDoStep="true" providesDirectionalDerivatives="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Acceleration" quantity="Acceleration" unit="m/s2"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logAll"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="1" causality="output" variability="continuous" initial="exact" start="1 0" unit="m">
      <Dimension start="2"/>
    </Float64>
    <Float64 name="der(x)" valueReference="2" causality="local" variability="continuous" initial="calculated" derivative="1">
      <Dimension start="2"/>
    </Float64>
    <Float64 name="g" valueReference="3" causality="parameter" variability="fixed" start="9.81" declaredType="Acceleration"/>
    <Float64 name="e" valueReference="4" causality="parameter" variability="tunable" start="0.7"/>
    <Float64 name="u" valueReference="5" causality="input" start="0" declaredType="Acceleration"/>
    <Int8 name="gain" valueReference="6" causality="input" variability="discrete" start="1"/>
    <Boolean name="enable" valueReference="7" causality="input" variability="discrete" start="true"/>
    <Float32 name="h32" valueReference="8" causality="output" variability="continuous" initial="calculated"/>
    <Int32 name="bounces" valueReference="9" causality="output" variability="discrete" initial="calculated"/>
    <UInt16 name="ticks" valueReference="10" causality="output" variability="discrete" initial="calculated"/>
    <Boolean name="resting" valueReference="11" causality="output" variability="discrete" initial="calculated"/>
    <String name="label" valueReference="12" causality="parameter" variability="fixed">
      <Start value="abc"/>
    </String>
    <UInt64 name="label_len" valueReference="13" causality="output" variability="discrete" initial="calculated"/>
    <Binary name="blob" valueReference="14" causality="parameter" variability="fixed">
      <Start value="0102ff"/>
    </Binary>
    <UInt8 name="blob_sum" valueReference="15" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="z" valueReference="16" causality="local" variability="continuous" initial="calculated"/>
    <Float64 name="error_at" valueReference="17" causality="parameter" variability="fixed" start="1e300"/>
    <Float64 name="discard_at" valueReference="18" causality="parameter" variability="fixed" start="1e300"/>
    <Float64 name="fatal_at" valueReference="19" causality="parameter" variability="fixed" start="1e300"/>
    <Int32 name="misbehave" valueReference="20" causality="parameter" variability="fixed" start="0"/>
    <Float64 name="v_min" valueReference="21" causality="parameter" variability="fixed" start="0.1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="8"/>
    <Output valueReference="9"/>
    <Output valueReference="10"/>
    <Output valueReference="11"/>
    <Output valueReference="13"/>
    <Output valueReference="15"/>
    <ContinuousStateDerivative valueReference="2"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="8"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="15"/>
    <EventIndicator valueReference="16"/>
  </ModelStructure>
</fmiModelDescription>
