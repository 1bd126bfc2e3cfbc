<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" fmiVersion="2.0" modelName="Foreign" guid="{0f1e2d3c-4b5a-6978-8796-a5b4c3d2e1f0}" description="A foreign FMU's description: types, units, states and derivatives" generationTool="hand" variableNamingConvention="structured" numberOfEventIndicators="1">
  <CoSimulation modelIdentifier="Foreign" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="false"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Mode"><Enumeration><Item name="off" value="1"/><Item name="on" value="2"/></Enumeration></SimpleType>
    <SimpleType name="Position"><Real quantity="Length" unit="m"/></SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="events"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" tolerance="1e-6" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="h" valueReference="1" causality="output" variability="continuous" initial="exact"><Real declaredType="Position" start="1"/></ScalarVariable>
    <ScalarVariable name="der(h)" valueReference="2" causality="local" variability="continuous" initial="calculated"><Real derivative="2"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="3" causality="output" variability="continuous" initial="exact" canHandleMultipleSetPerTimeInstant="true"><Real unit="m/s" start="0"/><Annotations><Tool name="x"/></Annotations></ScalarVariable>
    <ScalarVariable name="g" valueReference="4" causality="parameter" variability="fixed" initial="exact"><Real start="9.81" min="0"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="5" causality="input" variability="discrete"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
    <ScalarVariable name="count" valueReference="6" causality="output" variability="discrete" initial="calculated"><Integer/></ScalarVariable>
    <ScalarVariable name="on" valueReference="7" causality="input" variability="discrete"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="8" causality="parameter" variability="fixed"><String start="a &amp; b"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="2" dependencies=""/><Unknown index="4"/><Unknown index="7"/></Outputs>
    <Derivatives><Unknown index="3" dependencies="4"/></Derivatives>
    <InitialUnknowns><Unknown index="3"/><Unknown index="7"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
