<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="oscillator" guid="{me-oscillator-0001}" generationTool="quadload tests (hand-written C)" numberOfEventIndicators="0" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="oscillator" completedIntegratorStepNotNeeded="false"/>
  <DefaultExperiment startTime="0" stopTime="3.0" tolerance="1e-8" stepSize="0.01"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="x" valueReference="0" causality="output" variability="continuous" initial="exact"><Real start="1"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="der(x)" valueReference="1" causality="local" variability="continuous" initial="calculated"><Real derivative="1"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="v" valueReference="2" causality="output" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="der(v)" valueReference="3" causality="local" variability="continuous" initial="calculated"><Real derivative="3"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="w" valueReference="4" causality="parameter" variability="fixed" initial="exact"><Real start="2"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="u" valueReference="5" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="3"/></Outputs>
    <Derivatives><Unknown index="2"/><Unknown index="4"/></Derivatives>
    <InitialUnknowns><Unknown index="2"/><Unknown index="4"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
