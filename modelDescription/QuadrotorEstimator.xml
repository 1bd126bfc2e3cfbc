<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="QuadrotorEstimator"
  guid="{4a8e6d23-1b9c-4e7f-a052-6f3d9c8b2e17}"
  description="State estimator of the plain planar quadrotor: an extended Kalman filter over its model (exact Jacobians) fed the sensor's readings and the rotor thrusts, its state augmented with the external force on it, its mass error and the sensor's biases; innovation gating; the sensor's latency undone. Its noise model is the sensor's parameters of the same names."
  author="quadload developers"
  version="0.1.0"
  generationTool="quadload"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="QuadrotorEstimator"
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
    <Unit name="kg2"><BaseUnit kg="2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m2/s2"><BaseUnit m="2" s="-2"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="m/s1.5"/>
    <Unit name="m/s0.5"/>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N2"><BaseUnit kg="2" m="2" s="-4"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad2"><BaseUnit rad="2"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="rad2/s2"><BaseUnit rad="2" s="-2"/></Unit>
    <Unit name="rad/s1.5"/>
    <Unit name="rad/s0.5"/>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Estimator events: set-up, cable mode switches of the estimate, gated outliers"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.01"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="y_meas" valueReference="0" causality="input" variability="continuous" description="Measured horizontal position of the centre (the sensor output of this name)"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="z_meas" valueReference="1" causality="input" variability="continuous" description="Measured vertical position of the centre (the sensor output of this name)"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="phi_meas" valueReference="2" causality="input" variability="continuous" description="Measured pitch (the sensor output of this name)"><Real unit="rad" start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="dy_meas" valueReference="3" causality="input" variability="continuous" description="Measured horizontal velocity (the sensor output of this name)"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="dz_meas" valueReference="4" causality="input" variability="continuous" description="Measured vertical velocity (the sensor output of this name)"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="dphi_meas" valueReference="5" causality="input" variability="continuous" description="Measured pitch rate (the sensor output of this name)"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="F1" valueReference="12" causality="input" variability="continuous" description="Thrust of rotor 1 the plant was given over the last sample period, up to this sample (the tracker output; step the estimator before the tracker)"><Real unit="N" start="0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="F2" valueReference="13" causality="input" variability="continuous" description="Thrust of rotor 2 the plant was given over the last sample period"><Real unit="N" start="0"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="valid" valueReference="0" causality="input" variability="discrete" description="Whether the sensor delivered a reading at this sample (the sensor output of this name)"><Boolean start="true"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="y_est" valueReference="20" causality="output" variability="discrete" initial="calculated" description="Estimated horizontal position of the centre at the last sample"><Real unit="m"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="z_est" valueReference="21" causality="output" variability="discrete" initial="calculated" description="Estimated vertical position of the centre at the last sample"><Real unit="m"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="phi_est" valueReference="22" causality="output" variability="discrete" initial="calculated" description="Estimated pitch at the last sample"><Real unit="rad"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="dy_est" valueReference="23" causality="output" variability="discrete" initial="calculated" description="Estimated horizontal velocity at the last sample"><Real unit="m/s"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="dz_est" valueReference="24" causality="output" variability="discrete" initial="calculated" description="Estimated vertical velocity at the last sample"><Real unit="m/s"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="dphi_est" valueReference="25" causality="output" variability="discrete" initial="calculated" description="Estimated pitch rate at the last sample"><Real unit="rad/s"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="F_y_est" valueReference="28" causality="output" variability="discrete" initial="calculated" description="Estimated external force: horizontal force on the quadrotor"><Real unit="N"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="F_z_est" valueReference="29" causality="output" variability="discrete" initial="calculated" description="Estimated external force: vertical force on the quadrotor"><Real unit="N"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="mass_error_est" valueReference="32" causality="output" variability="discrete" initial="calculated" description="Estimated mass of the quadrotor in the plant minus the model's"><Real unit="kg"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="var_y" valueReference="40" causality="output" variability="discrete" initial="calculated" description="Variance of the estimate of y (the covariance's diagonal)"><Real unit="m2"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="var_z" valueReference="41" causality="output" variability="discrete" initial="calculated" description="Variance of the estimate of z (the covariance's diagonal)"><Real unit="m2"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="var_phi" valueReference="42" causality="output" variability="discrete" initial="calculated" description="Variance of the estimate of phi (the covariance's diagonal)"><Real unit="rad2"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="var_dy" valueReference="43" causality="output" variability="discrete" initial="calculated" description="Variance of the estimate of dy (the covariance's diagonal)"><Real unit="m2/s2"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="var_dz" valueReference="44" causality="output" variability="discrete" initial="calculated" description="Variance of the estimate of dz (the covariance's diagonal)"><Real unit="m2/s2"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="var_dphi" valueReference="45" causality="output" variability="discrete" initial="calculated" description="Variance of the estimate of dphi (the covariance's diagonal)"><Real unit="rad2/s2"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="var_F_y" valueReference="48" causality="output" variability="discrete" initial="calculated" description="Variance of the estimate of F_y"><Real unit="N2"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="var_F_z" valueReference="49" causality="output" variability="discrete" initial="calculated" description="Variance of the estimate of F_z"><Real unit="N2"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="var_mass_error" valueReference="52" causality="output" variability="discrete" initial="calculated" description="Variance of the mass error's estimate"><Real unit="kg2"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="nis" valueReference="53" causality="output" variability="discrete" initial="calculated" description="Normalized innovation squared of the channels taken at the last sample (chi-square with nis_channels degrees of freedom when the filter is consistent)"><Real unit="1"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="nis_channels" valueReference="2" causality="output" variability="discrete" initial="calculated" description="Channels taken at the last sample (the degrees of freedom of nis)"><Integer/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="gated_channels" valueReference="3" causality="output" variability="discrete" initial="calculated" description="Channels gated as outliers at the last sample"><Integer/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="initialized" valueReference="5" causality="output" variability="discrete" initial="calculated" description="True once a valid reading has arrived (before it the estimate is zero)"><Boolean/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="sample_period" valueReference="60" causality="parameter" variability="fixed" initial="exact" description="Seconds between samples; the readings are held in between"><Real unit="s" start="0.01" min="1e-06"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="sigma_position" valueReference="61" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the white noise on each position channel at every sample (&gt;= 0; 0: none)"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="sigma_angle" valueReference="62" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the white noise on each angle channel at every sample (&gt;= 0; 0: none)"><Real unit="rad" start="0"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="sigma_velocity" valueReference="63" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the white noise on each velocity channel at every sample (&gt;= 0; 0: none)"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="sigma_rate" valueReference="64" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the white noise on each rate channel at every sample (&gt;= 0; 0: none)"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="bias_position" valueReference="65" causality="parameter" variability="fixed" initial="exact" description="Bias random walk of each position channel from zero: its standard deviation after one second (&gt;= 0; 0: no bias)"><Real unit="m/s0.5" start="0"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="bias_angle" valueReference="66" causality="parameter" variability="fixed" initial="exact" description="Bias random walk of each angle channel from zero: its standard deviation after one second (&gt;= 0; 0: no bias)"><Real unit="rad/s0.5" start="0"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="bias_velocity" valueReference="67" causality="parameter" variability="fixed" initial="exact" description="Bias random walk of each velocity channel from zero: its standard deviation after one second (&gt;= 0; 0: no bias)"><Real unit="m/s1.5" start="0"/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="bias_rate" valueReference="68" causality="parameter" variability="fixed" initial="exact" description="Bias random walk of each rate channel from zero: its standard deviation after one second (&gt;= 0; 0: no bias)"><Real unit="rad/s1.5" start="0"/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="process_acceleration" valueReference="70" causality="parameter" variability="fixed" initial="exact" description="White translational acceleration on the rate states (the model's margin; &gt;= 0)"><Real unit="m/s1.5" start="0.01"/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="process_angular" valueReference="71" causality="parameter" variability="fixed" initial="exact" description="White angular acceleration on the angular rates (&gt;= 0)"><Real unit="rad/s1.5" start="0.01"/></ScalarVariable>
    <!-- 43 --><ScalarVariable name="force_sigma" valueReference="72" causality="parameter" variability="fixed" initial="exact" description="Stationary standard deviation of each external force (a Gauss-Markov process; &gt;= 0)"><Real unit="N" start="0.1"/></ScalarVariable>
    <!-- 44 --><ScalarVariable name="force_time_constant" valueReference="73" causality="parameter" variability="fixed" initial="exact" description="Correlation time of the external forces (&gt; 0)"><Real unit="s" start="1"/></ScalarVariable>
    <!-- 45 --><ScalarVariable name="mass_error_sigma" valueReference="74" causality="parameter" variability="fixed" initial="exact" description="Prior standard deviation of the mass error of the quadrotor (&gt;= 0)"><Real unit="kg" start="0.05"/></ScalarVariable>
    <!-- 46 --><ScalarVariable name="gate" valueReference="75" causality="parameter" variability="fixed" initial="exact" description="Innovation gate in standard deviations per channel (0: none); a channel beyond it is an outlier and skipped"><Real unit="1" start="5"/></ScalarVariable>
    <!-- 47 --><ScalarVariable name="max_substep" valueReference="76" causality="parameter" variability="fixed" initial="exact" description="Longest RK4 substep of the prediction (&gt; 0)"><Real unit="s" start="0.005" min="1e-06"/></ScalarVariable>
    <!-- 48 --><ScalarVariable name="m_Q" valueReference="80" causality="parameter" variability="fixed" initial="exact" description="Estimator model: quadrotor mass (&gt; 0; g &gt;= 0)"><Real unit="kg" start="0.5" min="0"/></ScalarVariable>
    <!-- 49 --><ScalarVariable name="J_Q" valueReference="83" causality="parameter" variability="fixed" initial="exact" description="Estimator model: pitch moment of inertia (&gt; 0; g &gt;= 0)"><Real unit="kg.m2" start="0.00232" min="0"/></ScalarVariable>
    <!-- 50 --><ScalarVariable name="l_Q" valueReference="84" causality="parameter" variability="fixed" initial="exact" description="Estimator model: arm length (&gt; 0; g &gt;= 0)"><Real unit="m" start="0.2" min="0"/></ScalarVariable>
    <!-- 51 --><ScalarVariable name="g" valueReference="85" causality="parameter" variability="fixed" initial="exact" description="Estimator model: gravitational acceleration (&gt; 0; g &gt;= 0)"><Real unit="m/s2" start="9.81" min="0"/></ScalarVariable>
    <!-- 52 --><ScalarVariable name="latency" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="The sensor's latency in samples (as the sensor's parameter of this name)"><Integer start="0" min="0" max="1000"/></ScalarVariable>
    <!-- 53 --><ScalarVariable name="gate_recovery" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="Samples in a row a channel may be gated before it is taken anyway (the filter, not the sensor, is then off)"><Integer start="5" min="0"/></ScalarVariable>
    <!-- 54 --><ScalarVariable name="measure_position" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="Whether the suite measures the position channels (false: they read 0 and are not used)"><Boolean start="true"/></ScalarVariable>
    <!-- 55 --><ScalarVariable name="measure_angle" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="Whether the suite measures the angle channels (false: they read 0 and are not used)"><Boolean start="true"/></ScalarVariable>
    <!-- 56 --><ScalarVariable name="measure_velocity" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="Whether the suite measures the velocity channels (false: they read 0 and are not used)"><Boolean start="true"/></ScalarVariable>
    <!-- 57 --><ScalarVariable name="measure_rate" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="Whether the suite measures the rate channels (false: they read 0 and are not used)"><Boolean start="true"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
