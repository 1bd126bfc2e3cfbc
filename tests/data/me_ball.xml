<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ball" guid="{me-ball-0001}" generationTool="quadload tests (hand-written C)" numberOfEventIndicators="1" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="ball" completedIntegratorStepNotNeeded="false"/>
  <DefaultExperiment startTime="0" stopTime="2.0" tolerance="1e-8" stepSize="0.01"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="h" valueReference="0" causality="output" variability="continuous" initial="exact"><Real start="1"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="der(h)" valueReference="1" causality="local" variability="continuous" initial="calculated"><Real derivative="1"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="v" valueReference="2" causality="output" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="der(v)" valueReference="3" causality="local" variability="continuous" initial="calculated"><Real derivative="3"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="g" valueReference="4" causality="parameter" variability="fixed" initial="exact"><Real start="9.81"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="e" valueReference="5" causality="parameter" variability="tunable" initial="exact"><Real start="0.7"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="bounces" valueReference="0" causality="output" variability="discrete" initial="exact"><Integer start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="3"/><Unknown index="7"/></Outputs>
    <Derivatives><Unknown index="2"/><Unknown index="4"/></Derivatives>
    <InitialUnknowns><Unknown index="2"/><Unknown index="4"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
