<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="QuadrotorLqr"
  guid="{539c3102-a349-4fa4-bbda-d4bc9149c3e0}"
  description="LQR trajectory tracker for the planar quadrotor without a load (the paper's first vehicle; the same code as LqrTracker over the vehicle model): u = u_ref - K (x - x_ref), brought inside [F_min, F_max] (the moment first, or per rotor: keep_moment), sampled every sample_period and held; offset-free under a model error when offset_free (the reference shifted to hold under the estimated force on the quadrotor's centre). Inputs named as QuadrotorPlant's outputs."
  author="quadload developers"
  version="0.1.0"
  generationTool="quadload"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="QuadrotorLqr"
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
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Controller events: reference loaded, QP fallbacks"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.01"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="y" valueReference="0" causality="input" variability="continuous" description="Measured horizontal position of the centre of mass"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="z" valueReference="1" causality="input" variability="continuous" description="Measured vertical position of the centre of mass (up)"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="phi" valueReference="2" causality="input" variability="continuous" description="Measured pitch angle"><Real unit="rad" start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="dy" valueReference="3" causality="input" variability="continuous" description="Measured horizontal velocity"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="dz" valueReference="4" causality="input" variability="continuous" description="Measured vertical velocity"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="dphi" valueReference="5" causality="input" variability="continuous" description="Measured pitch rate"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="F1" valueReference="20" causality="output" variability="discrete" initial="calculated" description="Commanded thrust of rotor 1, held between samples"><Real unit="N"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="F2" valueReference="21" causality="output" variability="discrete" initial="calculated" description="Commanded thrust of rotor 2, held between samples"><Real unit="N"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="tracking_error" valueReference="22" causality="output" variability="discrete" initial="calculated" description="|x - x_ref| (2-norm over the six states, SI units) at the last sample"><Real unit="1"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="y_ref" valueReference="24" causality="output" variability="discrete" initial="calculated" description="Reference horizontal position of the centre at the last sample"><Real unit="m"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="z_ref" valueReference="25" causality="output" variability="discrete" initial="calculated" description="Reference vertical position of the centre at the last sample"><Real unit="m"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="reference" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="Reference table (a quadrotor reference.csv: header time,y,z,phi,dy,dz,dphi,F1,F2): a path or a file: URI; empty: resources/reference.csv inside the FMU"><String start=""/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="F_min" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="Lower rotor thrust limit"><Real unit="N" start="0" min="0"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="F_max" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="Upper rotor thrust limit"><Real unit="N" start="5.7" min="0"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="sample_period" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="Controller sample period (commands are held in between)"><Real unit="s" start="0.01" min="1e-06"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="Q_y" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="State weight of y (diagonal of Q)"><Real unit="1" start="10" min="0"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="Q_z" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="State weight of z (diagonal of Q)"><Real unit="1" start="10" min="0"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="Q_phi" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="State weight of phi (diagonal of Q)"><Real unit="1" start="1" min="0"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="Q_dy" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="State weight of dy (diagonal of Q)"><Real unit="1" start="1" min="0"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="Q_dz" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="State weight of dz (diagonal of Q)"><Real unit="1" start="1" min="0"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="Q_dphi" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="State weight of dphi (diagonal of Q)"><Real unit="1" start="0.5" min="0"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="R_F1" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="Input weight of F1 (diagonal of R)"><Real unit="1" start="0.1" min="1e-12"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="R_F2" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="Input weight of F2 (diagonal of R)"><Real unit="1" start="0.1" min="1e-12"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="m_Q" valueReference="50" causality="parameter" variability="fixed" initial="exact" description="Controller model: quadrotor mass (&gt; 0)"><Real unit="kg" start="0.5" min="0"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="J_Q" valueReference="53" causality="parameter" variability="fixed" initial="exact" description="Controller model: pitch moment of inertia"><Real unit="kg.m2" start="0.00232" min="0"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="l_Q" valueReference="54" causality="parameter" variability="fixed" initial="exact" description="Controller model: arm length"><Real unit="m" start="0.2" min="0"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="g" valueReference="55" causality="parameter" variability="fixed" initial="exact" description="Controller model: gravitational acceleration"><Real unit="m/s2" start="9.81" min="0"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="lqr_mode" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="1: infinite-horizon gain of the local linearization at each reference point (the paper); 2: finite-horizon time-varying LQR along the whole reference"><Integer start="1" min="1" max="2"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="force_y" valueReference="26" causality="output" variability="discrete" initial="calculated" description="Offset-free tracking: estimated constant horizontal force on the quadrotor at the last sample (0 with offset_free = false)"><Real unit="N"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="force_z" valueReference="27" causality="output" variability="discrete" initial="calculated" description="Offset-free tracking: estimated constant vertical force on the quadrotor at the last sample (0 with offset_free = false)"><Real unit="N"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="mass_error" valueReference="28" causality="output" variability="discrete" initial="calculated" description="Offset-free tracking: estimated quadrotor mass of the plant minus the model's m_Q at the last sample (0 with offset_free = false)"><Real unit="kg"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="keep_moment" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="true: a command outside the rotor limits keeps the pitching moment (thrust difference) first and the collective thrust gets what is left; false: each rotor clipped on its own (the paper)"><Boolean start="true"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="offset_free" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="true: estimate a force on the quadrotor (a constant part and a mass error of the quadrotor) from the measured states and track the reference shifted to hold under it, so a model error leaves no steady offset; false: the paper's controller"><Boolean start="true"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="observer_forgetting" valueReference="57" causality="parameter" variability="fixed" initial="exact" description="Forgetting factor per sample of the force estimate (recursive least squares), in (0, 1): a memory of about 1 / (1 - observer_forgetting) samples"><Real unit="1" start="0.98" min="0" max="1"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="sigma_position" valueReference="61" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the Gaussian noise the controller adds to each measured position (y, z) at every sample, before the observer and the control law; 0: none (&gt;= 0)"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="sigma_angle" valueReference="62" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the noise added to each measured angle (&gt;= 0)"><Real unit="rad" start="0"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="sigma_velocity" valueReference="63" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the noise added to each measured velocity (&gt;= 0)"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="sigma_rate" valueReference="64" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the noise added to each measured angular rate (&gt;= 0)"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="noise_seed" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="Seed of the measurement noise: the noise of state i at sample k is a pure function of (noise_seed, k, i), the same on every run, after fmi2Reset and after a restored FMU state"><Integer start="0"/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="F_y_est" valueReference="8" causality="input" variability="continuous" description="Estimated external force (QuadrotorEstimator's output of this name): horizontal force on the quadrotor, taken as the disturbance the controller predicts and compensates (with use_estimated_forces), added to its own estimate when offset_free; 0: none"><Real unit="N" start="0"/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="F_z_est" valueReference="9" causality="input" variability="continuous" description="Estimated external force (QuadrotorEstimator's output of this name): vertical force on the quadrotor, taken as the disturbance the controller predicts and compensates (with use_estimated_forces), added to its own estimate when offset_free; 0: none"><Real unit="N" start="0"/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="mass_error_est" valueReference="10" causality="input" variability="continuous" description="Estimated mass of the quadrotor in the plant minus the model's (QuadrotorEstimator's output of this name), taken as the disturbance with the forces (with use_estimated_forces); 0: none"><Real unit="kg" start="0"/></ScalarVariable>
    <!-- 43 --><ScalarVariable name="use_estimated_forces" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="true: the inputs F_y_est, F_z_est and mass_error_est (an estimator's) are the force on the quadrotor the controller predicts with and compensates (the MPC over its horizon, the LQR by the shifted reference); false (default: on the project's gust and noise campaigns the noisy, lagging force estimate made slack cables and misses, experiment/README.md): they are ignored. Unwired they stay 0: no change either way"><Boolean start="false"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
