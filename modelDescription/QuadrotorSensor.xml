<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="QuadrotorSensor"
  guid="{2d7c4a19-5e8b-4f3a-b6d2-8e1f0c9a7b53}"
  description="Sensor suite of the plain planar quadrotor: at every sample_period each channel of a measured kind reads the true value (the plant's output) plus a bias random walk and white noise (outliers at outlier_rate), delivered latency samples later, a sample lost at dropout_rate (valid false, values held)."
  author="quadload developers"
  version="0.1.0"
  generationTool="quadload"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="QuadrotorSensor"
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
    <Category name="logEvents" description="Sensor events: set-up, lost samples"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.01"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="y" valueReference="0" causality="input" variability="continuous" description="True horizontal position of the centre (the plant output of this name)"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="z" valueReference="1" causality="input" variability="continuous" description="True vertical position of the centre (the plant output of this name)"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="phi" valueReference="2" causality="input" variability="continuous" description="True pitch (the plant output of this name)"><Real unit="rad" start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="dy" valueReference="3" causality="input" variability="continuous" description="True horizontal velocity (the plant output of this name)"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="dz" valueReference="4" causality="input" variability="continuous" description="True vertical velocity (the plant output of this name)"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="dphi" valueReference="5" causality="input" variability="continuous" description="True pitch rate (the plant output of this name)"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="y_meas" valueReference="20" causality="output" variability="discrete" initial="calculated" description="Measured horizontal position of the centre: the reading of y delivered at the last sample (held while a sample is lost)"><Real unit="m"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="z_meas" valueReference="21" causality="output" variability="discrete" initial="calculated" description="Measured vertical position of the centre: the reading of z delivered at the last sample (held while a sample is lost)"><Real unit="m"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="phi_meas" valueReference="22" causality="output" variability="discrete" initial="calculated" description="Measured pitch: the reading of phi delivered at the last sample (held while a sample is lost)"><Real unit="rad"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="dy_meas" valueReference="23" causality="output" variability="discrete" initial="calculated" description="Measured horizontal velocity: the reading of dy delivered at the last sample (held while a sample is lost)"><Real unit="m/s"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="dz_meas" valueReference="24" causality="output" variability="discrete" initial="calculated" description="Measured vertical velocity: the reading of dz delivered at the last sample (held while a sample is lost)"><Real unit="m/s"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="dphi_meas" valueReference="25" causality="output" variability="discrete" initial="calculated" description="Measured pitch rate: the reading of dphi delivered at the last sample (held while a sample is lost)"><Real unit="rad/s"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="valid" valueReference="0" causality="output" variability="discrete" initial="calculated" description="True when the last sample delivered a reading; false before the first one arrives (latency) and for a lost sample (dropout)"><Boolean/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="sample_period" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="Seconds between samples; the readings are held in between"><Real unit="s" start="0.01" min="1e-06"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="sigma_position" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the white noise on each position channel at every sample (&gt;= 0; 0: none)"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="sigma_angle" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the white noise on each angle channel at every sample (&gt;= 0; 0: none)"><Real unit="rad" start="0"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="sigma_velocity" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the white noise on each velocity channel at every sample (&gt;= 0; 0: none)"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="sigma_rate" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the white noise on each rate channel at every sample (&gt;= 0; 0: none)"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="bias_position" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="Bias random walk of each position channel from zero: its standard deviation after one second (&gt;= 0; 0: no bias)"><Real unit="m/s0.5" start="0"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="bias_angle" valueReference="46" causality="parameter" variability="fixed" initial="exact" description="Bias random walk of each angle channel from zero: its standard deviation after one second (&gt;= 0; 0: no bias)"><Real unit="rad/s0.5" start="0"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="bias_velocity" valueReference="47" causality="parameter" variability="fixed" initial="exact" description="Bias random walk of each velocity channel from zero: its standard deviation after one second (&gt;= 0; 0: no bias)"><Real unit="m/s1.5" start="0"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="bias_rate" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="Bias random walk of each rate channel from zero: its standard deviation after one second (&gt;= 0; 0: no bias)"><Real unit="rad/s1.5" start="0"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="dropout_rate" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="Probability that a sample is lost (in [0, 1))"><Real unit="1" start="0" min="0" max="1"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="outlier_rate" valueReference="50" causality="parameter" variability="fixed" initial="exact" description="Probability that a channel reading at a sample is an outlier (in [0, 1))"><Real unit="1" start="0" min="0" max="1"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="outlier_scale" valueReference="51" causality="parameter" variability="fixed" initial="exact" description="An outlier's standard deviation in multiples of its kind's sigma (&gt;= 1)"><Real unit="1" start="10" min="1"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="latency" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="Samples between a measurement and its delivery (0 to 1000)"><Integer start="0" min="0" max="1000"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="noise_seed" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="Seed of every draw: the noise, bias step, outlier and dropout of channel c at sample k are pure functions of (noise_seed, k, c), the same on every run, after fmi2Reset and after a restored FMU state; the white noise of state channel c is the trackers' noise of state c"><Integer start="0"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="measure_position" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="Whether the suite measures the position channels (false: they read 0 and are not used)"><Boolean start="true"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="measure_angle" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="Whether the suite measures the angle channels (false: they read 0 and are not used)"><Boolean start="true"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="measure_velocity" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="Whether the suite measures the velocity channels (false: they read 0 and are not used)"><Boolean start="true"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="measure_rate" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="Whether the suite measures the rate channels (false: they read 0 and are not used)"><Boolean start="true"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
