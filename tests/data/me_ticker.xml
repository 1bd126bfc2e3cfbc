<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ticker" guid="{me-ticker-0001}" generationTool="quadload tests (hand-written C)" numberOfEventIndicators="0" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="ticker" completedIntegratorStepNotNeeded="false"/>
  <DefaultExperiment startTime="0" stopTime="1.1" tolerance="1e-8" stepSize="0.1"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="s" valueReference="0" causality="output" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="der(s)" valueReference="1" causality="local" variability="continuous" initial="calculated"><Real derivative="1"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="period" valueReference="2" causality="parameter" variability="fixed" initial="exact"><Real start="0.25"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="ticks" valueReference="0" causality="output" variability="discrete" initial="exact"><Integer start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="4"/></Outputs>
    <Derivatives><Unknown index="2"/></Derivatives>
    <InitialUnknowns><Unknown index="2"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
