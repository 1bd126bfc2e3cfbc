<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="MpcTracker"
  guid="{c41d7b92-0e6a-4f35-b8d4-93a2e17f5c08}"
  description="MPC trajectory tracker for the planar quadrotor with a suspended load (paper eq. 10): a QP over the horizon N of the model linearized along the reference, solved by Clarabel every sample_period; the saturated LQR input when a QP fails; offset-free under a model error when offset_free (prediction and reference shifted to hold under the estimated force on the load); obstacle-aware with the plan's corridor when obstacle_constraints."
  author="quadload developers"
  version="0.1.0"
  generationTool="quadload"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="MpcTracker"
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
    <!-- 1 --><ScalarVariable name="y_L" valueReference="0" causality="input" variability="continuous" description="Measured load horizontal position"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="z_L" valueReference="1" causality="input" variability="continuous" description="Measured load vertical position"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="phi_L" valueReference="2" causality="input" variability="continuous" description="Measured cable angle from the vertical"><Real unit="rad" start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="phi_Q" valueReference="3" causality="input" variability="continuous" description="Measured quadrotor pitch"><Real unit="rad" start="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="dy_L" valueReference="4" causality="input" variability="continuous" description="Measured load horizontal velocity"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="dz_L" valueReference="5" causality="input" variability="continuous" description="Measured load vertical velocity"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="dphi_L" valueReference="6" causality="input" variability="continuous" description="Measured rate of phi_L"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="dphi_Q" valueReference="7" causality="input" variability="continuous" description="Measured pitch rate"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="F1" valueReference="20" causality="output" variability="discrete" initial="calculated" description="Commanded thrust of rotor 1, held between samples"><Real unit="N"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="F2" valueReference="21" causality="output" variability="discrete" initial="calculated" description="Commanded thrust of rotor 2, held between samples"><Real unit="N"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="tracking_error" valueReference="22" causality="output" variability="discrete" initial="calculated" description="|x - x_ref| (2-norm over the eight states, SI units) at the last sample"><Real unit="1"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="y_L_ref" valueReference="24" causality="output" variability="discrete" initial="calculated" description="Reference load horizontal position at the last sample"><Real unit="m"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="z_L_ref" valueReference="25" causality="output" variability="discrete" initial="calculated" description="Reference load vertical position at the last sample"><Real unit="m"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="qp_solve_time" valueReference="23" causality="output" variability="discrete" initial="calculated" description="Time to build and solve the QP at the last sample"><Real unit="s"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="qp_iterations" valueReference="0" causality="output" variability="discrete" initial="calculated" description="Clarabel iterations at the last sample"><Integer/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="fallback_count" valueReference="1" causality="output" variability="discrete" initial="calculated" description="Samples where the QP failed and the clipped LQR input was applied"><Integer/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="reference" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="Reference table (reference.csv of quadload plan): a path or a file: URI; empty: resources/reference.csv inside the FMU"><String start=""/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="F_min" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="Lower rotor thrust limit"><Real unit="N" start="0" min="0"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="F_max" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="Upper rotor thrust limit"><Real unit="N" start="5.7" min="0"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="sample_period" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="Controller sample period (commands are held in between)"><Real unit="s" start="0.01" min="1e-06"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="Q_y_L" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="State weight of y_L (diagonal of Q)"><Real unit="1" start="10" min="0"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="Q_z_L" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="State weight of z_L (diagonal of Q)"><Real unit="1" start="10" min="0"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="Q_phi_L" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="State weight of phi_L (diagonal of Q)"><Real unit="1" start="2" min="0"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="Q_phi_Q" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="State weight of phi_Q (diagonal of Q)"><Real unit="1" start="1" min="0"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="Q_dy_L" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="State weight of dy_L (diagonal of Q)"><Real unit="1" start="1" min="0"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="Q_dz_L" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="State weight of dz_L (diagonal of Q)"><Real unit="1" start="1" min="0"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="Q_dphi_L" valueReference="46" causality="parameter" variability="fixed" initial="exact" description="State weight of dphi_L (diagonal of Q)"><Real unit="1" start="0.5" min="0"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="Q_dphi_Q" valueReference="47" causality="parameter" variability="fixed" initial="exact" description="State weight of dphi_Q (diagonal of Q)"><Real unit="1" start="0.1" min="0"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="R_F1" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="Input weight of F1 (diagonal of R)"><Real unit="1" start="0.1" min="1e-12"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="R_F2" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="Input weight of F2 (diagonal of R)"><Real unit="1" start="0.1" min="1e-12"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="m_Q" valueReference="50" causality="parameter" variability="fixed" initial="exact" description="Controller model: quadrotor mass"><Real unit="kg" start="0.5" min="0"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="m_L" valueReference="51" causality="parameter" variability="fixed" initial="exact" description="Controller model: load mass"><Real unit="kg" start="0.08" min="0"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="l" valueReference="52" causality="parameter" variability="fixed" initial="exact" description="Controller model: cable length"><Real unit="m" start="1" min="0"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="J_Q" valueReference="53" causality="parameter" variability="fixed" initial="exact" description="Controller model: pitch moment of inertia"><Real unit="kg.m2" start="0.00232" min="0"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="l_Q" valueReference="54" causality="parameter" variability="fixed" initial="exact" description="Controller model: arm length"><Real unit="m" start="0.2" min="0"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="g" valueReference="55" causality="parameter" variability="fixed" initial="exact" description="Controller model: gravitational acceleration"><Real unit="m/s2" start="9.81" min="0"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="phi_Q_max" valueReference="56" causality="parameter" variability="fixed" initial="exact" description="MPC state bound |phi_Q| &lt;= phi_Q_max; 0: none"><Real unit="rad" start="0" min="0"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="N" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="MPC horizon (samples)"><Integer start="20" min="1" max="500"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="load_force_y" valueReference="26" causality="output" variability="discrete" initial="calculated" description="Offset-free tracking: estimated constant horizontal force on the load at the last sample (0 with offset_free = false)"><Real unit="N"/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="load_force_z" valueReference="27" causality="output" variability="discrete" initial="calculated" description="Offset-free tracking: estimated constant vertical force on the load at the last sample (0 with offset_free = false)"><Real unit="N"/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="load_mass_error" valueReference="28" causality="output" variability="discrete" initial="calculated" description="Offset-free tracking: estimated load mass of the plant minus the model's m_L at the last sample (0 with offset_free = false)"><Real unit="kg"/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="keep_moment" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="true: a command outside the rotor limits keeps the pitching moment (thrust difference) first and the collective thrust gets what is left; false: each rotor clipped on its own (the paper)"><Boolean start="true"/></ScalarVariable>
    <!-- 43 --><ScalarVariable name="offset_free" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="true: estimate a force on the load (a constant part and a load mass error) from the measured states and track the reference shifted to hold under it, so a model error leaves no steady offset; false: the paper's controller"><Boolean start="true"/></ScalarVariable>
    <!-- 44 --><ScalarVariable name="observer_forgetting" valueReference="57" causality="parameter" variability="fixed" initial="exact" description="Forgetting factor per sample of the force estimate (recursive least squares), in (0, 1): a memory of about 1 / (1 - observer_forgetting) samples"><Real unit="1" start="0.98" min="0" max="1"/></ScalarVariable>
    <!-- 45 --><ScalarVariable name="obstacle_slack" valueReference="29" causality="output" variability="discrete" initial="calculated" description="Obstacle-aware MPC: the largest slack of the obstacle rows over the horizon at the last sample (0: every row holds)"><Real unit="m"/></ScalarVariable>
    <!-- 46 --><ScalarVariable name="corridor" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="Corridor table (corridor.csv of quadload plan: separating lines between the bodies and the obstacles at the plan's knots): a path or a file: URI; empty: resources/corridor.csv inside the FMU when the reference is the embedded one too, else no obstacle rows"><String start=""/></ScalarVariable>
    <!-- 47 --><ScalarVariable name="obstacle_constraints" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="true: keep the bodies' vertices on the free side of the corridor's lines at every second predicted step (softened by slacks under an exact penalty); false: the paper's obstacle-blind MPC"><Boolean start="true"/></ScalarVariable>
    <!-- 48 --><ScalarVariable name="obstacle_margin" valueReference="58" causality="parameter" variability="fixed" initial="exact" description="Distance the bodies' vertices keep from the corridor's lines"><Real unit="m" start="0.01" min="0"/></ScalarVariable>
    <!-- 49 --><ScalarVariable name="obstacle_penalty" valueReference="59" causality="parameter" variability="fixed" initial="exact" description="Exact (L1) penalty per metre of obstacle-row violation and constrained step"><Real unit="1" start="1000" min="0"/></ScalarVariable>
    <!-- 50 --><ScalarVariable name="qp_path" valueReference="60" causality="output" variability="discrete" initial="calculated" description="Which path solved the last sample's QP: 0 unconstrained optimum (Riccati), 1 guessed input bounds, 2 dual active set, 3 softened obstacle rows (a slack active), 4 Clarabel, 5 none (the clipped LQR input was applied); -1 before the first sample"><Integer/></ScalarVariable>
    <!-- 51 --><ScalarVariable name="sigma_position" valueReference="61" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the Gaussian noise the controller adds to each measured position (y, z) at every sample, before the observer and the control law; 0: none (&gt;= 0)"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 52 --><ScalarVariable name="sigma_angle" valueReference="62" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the noise added to each measured angle (&gt;= 0)"><Real unit="rad" start="0"/></ScalarVariable>
    <!-- 53 --><ScalarVariable name="sigma_velocity" valueReference="63" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the noise added to each measured velocity (&gt;= 0)"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 54 --><ScalarVariable name="sigma_rate" valueReference="64" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the noise added to each measured angular rate (&gt;= 0)"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 55 --><ScalarVariable name="noise_seed" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="Seed of the measurement noise: the noise of state i at sample k is a pure function of (noise_seed, k, i), the same on every run, after fmi2Reset and after a restored FMU state"><Integer start="0"/></ScalarVariable>
    <!-- 56 --><ScalarVariable name="F_Ly_est" valueReference="8" causality="input" variability="continuous" description="Estimated external force (QuadLoadEstimator's output of this name): horizontal force on the load, taken as the disturbance the controller predicts and compensates (with use_estimated_forces), added to its own estimate when offset_free; 0: none"><Real unit="N" start="0"/></ScalarVariable>
    <!-- 57 --><ScalarVariable name="F_Lz_est" valueReference="9" causality="input" variability="continuous" description="Estimated external force (QuadLoadEstimator's output of this name): vertical force on the load, taken as the disturbance the controller predicts and compensates (with use_estimated_forces), added to its own estimate when offset_free; 0: none"><Real unit="N" start="0"/></ScalarVariable>
    <!-- 58 --><ScalarVariable name="mass_error_est" valueReference="10" causality="input" variability="continuous" description="Estimated mass of the load in the plant minus the model's (QuadLoadEstimator's output of this name), taken as the disturbance with the forces (with use_estimated_forces); 0: none"><Real unit="kg" start="0"/></ScalarVariable>
    <!-- 59 --><ScalarVariable name="use_estimated_forces" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="true: the inputs F_Ly_est, F_Lz_est and mass_error_est (an estimator's) are the force on the load the controller predicts with and compensates (the MPC over its horizon, the LQR by the shifted reference); false (default: on the project's gust and noise campaigns the noisy, lagging force estimate made slack cables and misses, experiment/README.md): they are ignored. Unwired they stay 0: no change either way"><Boolean start="false"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="45"/>
      <Unknown index="50"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="45"/>
      <Unknown index="50"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
