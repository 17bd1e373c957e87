<?xml version="1.0" encoding="UTF-8"?>
<!-- GENERATED FILE: do not edit. Generated from fmu/src/variables.rs by fmu/src/bin/gen_model_description.rs. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="AnimalGaits"
  guid="{26e9e670-548e-8155-a72f-70cc16c19d3c}"
  description="Animal Gaits quadruped controller (A1, Aliengo, Laikago). Inputs: velocity command and the robot's measured state; output: joint torques. This version stands the robot up: joint PD to the standing pose along a quintic rise from the measured start pose, plus gravity compensation shared by the four stance feet."
  version="0.1.0"
  generationTool="animal_gaits_fmu 0.1.0"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="AnimalGaits"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="false"
    providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m/rad"><BaseUnit kg="1" m="2" s="-2" rad="-1"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Life-cycle events: instantiation, robot loaded, reset, terminate"/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages of calls that return fmi2Discard"/>
    <Category name="logStatusError" description="Why a call returned fmi2Error (always reported)"/>
    <Category name="logStatusFatal" description="Why a call returned fmi2Fatal (always reported)"/>
    <Category name="logAll" description="All of the above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.0020833333333333333"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="cmd.vx" valueReference="0" description="Commanded forward speed, base frame" causality="input" variability="continuous">
      <Real unit="m/s" min="-1.5" max="1.5" start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="cmd.vy" valueReference="1" description="Commanded sideways speed, base frame (positive left)" causality="input" variability="continuous">
      <Real unit="m/s" min="-1" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="cmd.wz" valueReference="2" description="Commanded turning rate about the base z axis (positive counter-clockwise)" causality="input" variability="continuous">
      <Real unit="rad/s" min="-2" max="2" start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="base.p[1]" valueReference="3" description="Trunk origin position, world frame: x" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="base.p[2]" valueReference="4" description="Trunk origin position, world frame: y" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="base.p[3]" valueReference="5" description="Trunk origin position, world frame: z" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="base.quat[1]" valueReference="6" description="Trunk orientation as a unit quaternion (w, x, y, z), rotating base to world: w" causality="input" variability="continuous">
      <Real unit="1" start="1"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="base.quat[2]" valueReference="7" description="Trunk orientation as a unit quaternion (w, x, y, z), rotating base to world: x" causality="input" variability="continuous">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="base.quat[3]" valueReference="8" description="Trunk orientation as a unit quaternion (w, x, y, z), rotating base to world: y" causality="input" variability="continuous">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="base.quat[4]" valueReference="9" description="Trunk orientation as a unit quaternion (w, x, y, z), rotating base to world: z" causality="input" variability="continuous">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="base.v[1]" valueReference="10" description="Trunk origin linear velocity, world frame: x" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="base.v[2]" valueReference="11" description="Trunk origin linear velocity, world frame: y" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="base.v[3]" valueReference="12" description="Trunk origin linear velocity, world frame: z" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="base.w[1]" valueReference="13" description="Trunk angular velocity, body (trunk) frame, as a gyro measures it: x" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="base.w[2]" valueReference="14" description="Trunk angular velocity, body (trunk) frame, as a gyro measures it: y" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="base.w[3]" valueReference="15" description="Trunk angular velocity, body (trunk) frame, as a gyro measures it: z" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="q[1]" valueReference="16" description="Measured joint angle: FR_hip_joint" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="q[2]" valueReference="17" description="Measured joint angle: FR_thigh_joint" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="q[3]" valueReference="18" description="Measured joint angle: FR_calf_joint" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="q[4]" valueReference="19" description="Measured joint angle: FL_hip_joint" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="q[5]" valueReference="20" description="Measured joint angle: FL_thigh_joint" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="q[6]" valueReference="21" description="Measured joint angle: FL_calf_joint" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="q[7]" valueReference="22" description="Measured joint angle: RR_hip_joint" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="q[8]" valueReference="23" description="Measured joint angle: RR_thigh_joint" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="q[9]" valueReference="24" description="Measured joint angle: RR_calf_joint" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="q[10]" valueReference="25" description="Measured joint angle: RL_hip_joint" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="q[11]" valueReference="26" description="Measured joint angle: RL_thigh_joint" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="q[12]" valueReference="27" description="Measured joint angle: RL_calf_joint" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="qd[1]" valueReference="28" description="Measured joint rate: FR_hip_joint" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="qd[2]" valueReference="29" description="Measured joint rate: FR_thigh_joint" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="qd[3]" valueReference="30" description="Measured joint rate: FR_calf_joint" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="qd[4]" valueReference="31" description="Measured joint rate: FL_hip_joint" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="qd[5]" valueReference="32" description="Measured joint rate: FL_thigh_joint" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="qd[6]" valueReference="33" description="Measured joint rate: FL_calf_joint" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="qd[7]" valueReference="34" description="Measured joint rate: RR_hip_joint" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="qd[8]" valueReference="35" description="Measured joint rate: RR_thigh_joint" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="qd[9]" valueReference="36" description="Measured joint rate: RR_calf_joint" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="qd[10]" valueReference="37" description="Measured joint rate: RL_hip_joint" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="qd[11]" valueReference="38" description="Measured joint rate: RL_thigh_joint" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="qd[12]" valueReference="39" description="Measured joint rate: RL_calf_joint" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="tau[1]" valueReference="40" description="Joint torque command (computed in fmi2DoStep from the inputs at its currentCommunicationPoint): FR_hip_joint" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="tau[2]" valueReference="41" description="Joint torque command (computed in fmi2DoStep from the inputs at its currentCommunicationPoint): FR_thigh_joint" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="tau[3]" valueReference="42" description="Joint torque command (computed in fmi2DoStep from the inputs at its currentCommunicationPoint): FR_calf_joint" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="tau[4]" valueReference="43" description="Joint torque command (computed in fmi2DoStep from the inputs at its currentCommunicationPoint): FL_hip_joint" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="tau[5]" valueReference="44" description="Joint torque command (computed in fmi2DoStep from the inputs at its currentCommunicationPoint): FL_thigh_joint" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="tau[6]" valueReference="45" description="Joint torque command (computed in fmi2DoStep from the inputs at its currentCommunicationPoint): FL_calf_joint" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="tau[7]" valueReference="46" description="Joint torque command (computed in fmi2DoStep from the inputs at its currentCommunicationPoint): RR_hip_joint" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="tau[8]" valueReference="47" description="Joint torque command (computed in fmi2DoStep from the inputs at its currentCommunicationPoint): RR_thigh_joint" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="tau[9]" valueReference="48" description="Joint torque command (computed in fmi2DoStep from the inputs at its currentCommunicationPoint): RR_calf_joint" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="tau[10]" valueReference="49" description="Joint torque command (computed in fmi2DoStep from the inputs at its currentCommunicationPoint): RL_hip_joint" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="tau[11]" valueReference="50" description="Joint torque command (computed in fmi2DoStep from the inputs at its currentCommunicationPoint): RL_thigh_joint" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="tau[12]" valueReference="51" description="Joint torque command (computed in fmi2DoStep from the inputs at its currentCommunicationPoint): RL_calf_joint" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="stand.kp" valueReference="52" description="Standing controller: joint PD stiffness" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" min="0" max="500" start="80"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="stand.kd" valueReference="53" description="Standing controller: joint PD damping" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" min="0" max="50" start="2"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="stand.rise_time" valueReference="54" description="Standing controller: duration of the smooth rise from the measured start pose to the standing pose" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.1" max="10" start="1.5"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="robot" valueReference="0" description="Robot to control: a1, aliengo or laikago (its files are packed in resources/robots/&lt;robot&gt;.toml and .urdf)" causality="parameter" variability="fixed" initial="exact">
      <String start="a1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies=""/>
      <Unknown index="48" dependencies=""/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies=""/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies=""/>
      <Unknown index="48" dependencies=""/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies=""/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
