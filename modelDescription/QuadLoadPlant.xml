<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="QuadLoadPlant"
  guid="{5d0c6a57-9e2b-4c1a-8f3e-2a7d4b6c9e10}"
  description="Planar quadrotor carrying a cable-suspended load: taut and slack cable (hybrid), or a rigid rod; external forces on the load and on the quadrotor as inputs (disturbances). Integrated with adaptive Dormand-Prince 5(4) and located cable switching times."
  author="quadload developers"
  version="0.1.0"
  generationTool="quadload"
  variableNamingConvention="flat"
  numberOfEventIndicators="2">

  <ModelExchange
    modelIdentifier="QuadLoadPlant"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true"/>

  <CoSimulation
    modelIdentifier="QuadLoadPlant"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true"/>

  <UnitDefinitions>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Cable switches: slack, re-tautening jerks"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="5" tolerance="1e-06" stepSize="0.01"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="y_L" valueReference="0" causality="output" variability="continuous" initial="exact" description="Load horizontal position"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="z_L" valueReference="1" causality="output" variability="continuous" initial="exact" description="Load vertical position"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="phi_L" valueReference="2" causality="output" variability="continuous" initial="exact" description="Angle of the load-to-quadrotor line from the vertical"><Real unit="rad" start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="phi_Q" valueReference="3" causality="output" variability="continuous" initial="exact" description="Quadrotor pitch"><Real unit="rad" start="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="dy_L" valueReference="4" causality="output" variability="continuous" initial="exact" description="Load horizontal velocity"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="dz_L" valueReference="5" causality="output" variability="continuous" initial="exact" description="Load vertical velocity"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="dphi_L" valueReference="6" causality="output" variability="continuous" initial="exact" description="Rate of phi_L"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="dphi_Q" valueReference="7" causality="output" variability="continuous" initial="exact" description="Quadrotor pitch rate"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="y_Q" valueReference="8" causality="output" variability="continuous" initial="calculated" description="Quadrotor horizontal position"><Real unit="m"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="z_Q" valueReference="9" causality="output" variability="continuous" initial="calculated" description="Quadrotor vertical position"><Real unit="m"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="dy_Q" valueReference="10" causality="output" variability="continuous" initial="calculated" description="Quadrotor horizontal velocity"><Real unit="m/s"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="dz_Q" valueReference="11" causality="output" variability="continuous" initial="calculated" description="Quadrotor vertical velocity"><Real unit="m/s"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="T" valueReference="12" causality="output" variability="continuous" initial="calculated" description="Link tension (zero while the cable is slack, negative when a rod is in compression)"><Real unit="N"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="cable_slack" valueReference="13" causality="output" variability="discrete" initial="calculated" description="True while the cable is slack"><Boolean/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="F1" valueReference="20" causality="input" variability="continuous" description="Thrust of rotor 1 (moment M = l_Q (F2 - F1))"><Real unit="N" start="2.8449"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="F2" valueReference="21" causality="input" variability="continuous" description="Thrust of rotor 2"><Real unit="N" start="2.8449"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="F_Ly" valueReference="22" causality="input" variability="continuous" description="External force on the load, horizontal (world frame; a disturbance such as a gust)"><Real unit="N" start="0"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="F_Lz" valueReference="23" causality="input" variability="continuous" description="External force on the load, vertical (world frame, z up)"><Real unit="N" start="0"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="F_Qy" valueReference="24" causality="input" variability="continuous" description="External force on the quadrotor at its centre of mass, horizontal (no moment)"><Real unit="N" start="0"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="F_Qz" valueReference="25" causality="input" variability="continuous" description="External force on the quadrotor at its centre of mass, vertical"><Real unit="N" start="0"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="m_Q" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="Quadrotor mass (&gt; 0)"><Real unit="kg" start="0.5" min="0"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="m_L" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="Load mass (&gt; 0)"><Real unit="kg" start="0.08" min="0"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="l" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="Cable (or rod) length (&gt; 0)"><Real unit="m" start="1" min="0"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="J_Q" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="Quadrotor pitch moment of inertia (&gt; 0)"><Real unit="kg.m2" start="0.00232" min="0"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="l_Q" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="Quadrotor arm length, centre to rotor (&gt; 0)"><Real unit="m" start="0.2" min="0"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="g" valueReference="35" causality="parameter" variability="fixed" initial="exact" description="Gravitational acceleration"><Real unit="m/s2" start="9.81" min="0"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="rtol" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="Integrator relative tolerance (absolute tolerance is the same), used when fmi2SetupExperiment gives none"><Real unit="1" start="1e-06" min="1e-14" max="0.1"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="rigid_rod" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="True: the link is a rigid rod (always taut, may be in compression); false: a cable"><Boolean start="false"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="r" valueReference="15" causality="local" variability="continuous" initial="calculated" description="Load-to-quadrotor distance (= l while taut): with dr, the continuous states beside y_L .. dphi_Q that serve both cable modes"><Real unit="m"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="dr" valueReference="16" causality="local" variability="continuous" initial="calculated" description="Rate of r (0 while taut)"><Real unit="m/s"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="der(y_L)" valueReference="40" causality="local" variability="continuous" initial="calculated"><Real unit="m/s" derivative="1"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="der(z_L)" valueReference="41" causality="local" variability="continuous" initial="calculated"><Real unit="m/s" derivative="2"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="der(phi_L)" valueReference="42" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s" derivative="3"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="der(phi_Q)" valueReference="43" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s" derivative="4"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="der(dy_L)" valueReference="44" causality="local" variability="continuous" initial="calculated"><Real unit="m/s2" derivative="5"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="der(dz_L)" valueReference="45" causality="local" variability="continuous" initial="calculated"><Real unit="m/s2" derivative="6"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="der(dphi_L)" valueReference="46" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s2" derivative="7"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="der(dphi_Q)" valueReference="47" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s2" derivative="8"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="der(r)" valueReference="48" causality="local" variability="continuous" initial="calculated"><Real unit="m/s" derivative="29"/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="der(dr)" valueReference="49" causality="local" variability="continuous" initial="calculated"><Real unit="m/s2" derivative="30"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="1"/>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
    </Outputs>
    <Derivatives>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
