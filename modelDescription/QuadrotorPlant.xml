<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="QuadrotorPlant"
  guid="{de3e5fe1-f4cc-4ce2-a964-373b7c575c86}"
  description="Planar quadrotor without a load (the paper's first vehicle): m ddy = -F sin phi, m ddz = F cos phi - m g, J ddphi = M with F = F1 + F2, M = l_Q (F2 - F1). Integrated with adaptive Dormand-Prince 5(4)."
  author="quadload developers"
  version="0.1.0"
  generationTool="quadload"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="QuadrotorPlant"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Initialization (the tolerance in force) and, per communication step, the Dormand-Prince steps taken; the smooth model has no switching events"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="5" tolerance="1e-06" stepSize="0.01"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="y" valueReference="0" causality="output" variability="continuous" initial="exact" description="Horizontal position of the centre of mass"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="z" valueReference="1" causality="output" variability="continuous" initial="exact" description="Vertical position of the centre of mass (up)"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="phi" valueReference="2" causality="output" variability="continuous" initial="exact" description="Pitch angle: the thrust acts along (-sin phi, cos phi)"><Real unit="rad" start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="dy" valueReference="3" causality="output" variability="continuous" initial="exact" description="Horizontal velocity"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="dz" valueReference="4" causality="output" variability="continuous" initial="exact" description="Vertical velocity"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="dphi" valueReference="5" causality="output" variability="continuous" initial="exact" description="Pitch rate"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="F" valueReference="6" causality="output" variability="continuous" initial="calculated" description="Collective thrust F = F1 + F2"><Real unit="N"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="M" valueReference="7" causality="output" variability="continuous" initial="calculated" description="Pitching moment M = l_Q (F2 - F1)"><Real unit="N.m"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="F1" valueReference="20" causality="input" variability="continuous" description="Thrust of rotor 1 (moment M = l_Q (F2 - F1))"><Real unit="N" start="2.4525"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="F2" valueReference="21" causality="input" variability="continuous" description="Thrust of rotor 2"><Real unit="N" start="2.4525"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="m_Q" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="Quadrotor mass (&gt; 0)"><Real unit="kg" start="0.5" min="0"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="J_Q" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="Quadrotor pitch moment of inertia (&gt; 0)"><Real unit="kg.m2" start="0.00232" min="0"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="l_Q" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="Quadrotor arm length, centre to rotor (&gt; 0)"><Real unit="m" start="0.2" min="0"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="g" valueReference="35" causality="parameter" variability="fixed" initial="exact" description="Gravitational acceleration"><Real unit="m/s2" start="9.81" min="0"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="rtol" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="Integrator relative tolerance (absolute tolerance is the same), used when fmi2SetupExperiment gives none"><Real unit="1" start="1e-06" min="1e-14" max="0.1"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <!-- The state at a communication point does not depend on the inputs set there. -->
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies="9 10" dependenciesKind="constant constant"/>
      <Unknown index="8" dependencies="9 10" dependenciesKind="fixed fixed"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="7" dependencies="9 10" dependenciesKind="constant constant"/>
      <Unknown index="8" dependencies="9 10 13"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
