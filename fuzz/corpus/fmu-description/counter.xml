<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" fmiVersion="2.0" modelName="counter" guid="{counter-0001}" generationTool="hand-written C" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="counter" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output" variability="continuous" initial="exact"><Real start="1.0"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous" canHandleMultipleSetPerTimeInstant="true"><Real start="0.0"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="2" causality="output" variability="discrete"><Integer/></ScalarVariable>
    <ScalarVariable name="enable" valueReference="3" causality="input" variability="discrete"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="gain" valueReference="4" causality="input" variability="discrete"><Integer start="1"/></ScalarVariable>
    <ScalarVariable name="discard_at" valueReference="5" causality="parameter" variability="fixed"><Real start="1e300"/></ScalarVariable>
    <ScalarVariable name="error_at" valueReference="6" causality="parameter" variability="fixed"><Real start="1e300"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="7" causality="parameter" variability="fixed"><String start="abc"/><Annotations><Tool name="note"/></Annotations></ScalarVariable>
    <ScalarVariable name="label_len" valueReference="8" causality="output" variability="discrete"><Integer/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="3"/><Unknown index="9"/></Outputs>
    <InitialUnknowns><Unknown index="3"/><Unknown index="9"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
