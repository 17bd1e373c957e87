<?xml version="1.0" encoding="UTF-8"?>
<!-- GENERATED FILE: do not edit. Generated from fmu/src/variables.rs by fmu/src/bin/gen_model_description.rs. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="AnimalGaits"
  guid="{63127d4d-1bd9-860e-a708-c118d53d0d5e}"
  description="Animal Gaits quadruped controller (Unitree A1, Aliengo, Laikago) after Kang, Zimmermann and Coros (IROS 2021). Inputs: a velocity command and the robot's measured state; outputs: joint torques and diagnostics. It rises from the measured pose to the standing pose, then walks with gaits from dog motion capture (motion matching) or a fixed trot: a 30 Hz single-rigid-body MPC plans the ground reaction forces and a 120 Hz whole-body QP turns them into torques. Outside its envelope (a joint past its limit, the trunk tilted beyond 30 degrees, no foot on the ground) it holds and reports `fault`, then rises again."
  version="0.1.0"
  generationTool="animal_gaits_fmu 0.1.0"
  generationDateAndTime="2026-12-17T06:00:00Z"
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
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="1/kg2"><BaseUnit kg="-2"/></Unit>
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
      <Real unit="m" start="0.14612894495810747"/>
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
      <Real unit="rad" start="1.25"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="q[3]" valueReference="18" description="Measured joint angle: FR_calf_joint" causality="input" variability="continuous">
      <Real unit="rad" start="-2.5"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="q[4]" valueReference="19" description="Measured joint angle: FL_hip_joint" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="q[5]" valueReference="20" description="Measured joint angle: FL_thigh_joint" causality="input" variability="continuous">
      <Real unit="rad" start="1.25"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="q[6]" valueReference="21" description="Measured joint angle: FL_calf_joint" causality="input" variability="continuous">
      <Real unit="rad" start="-2.5"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="q[7]" valueReference="22" description="Measured joint angle: RR_hip_joint" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="q[8]" valueReference="23" description="Measured joint angle: RR_thigh_joint" causality="input" variability="continuous">
      <Real unit="rad" start="1.25"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="q[9]" valueReference="24" description="Measured joint angle: RR_calf_joint" causality="input" variability="continuous">
      <Real unit="rad" start="-2.5"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="q[10]" valueReference="25" description="Measured joint angle: RL_hip_joint" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="q[11]" valueReference="26" description="Measured joint angle: RL_thigh_joint" causality="input" variability="continuous">
      <Real unit="rad" start="1.25"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="q[12]" valueReference="27" description="Measured joint angle: RL_calf_joint" causality="input" variability="continuous">
      <Real unit="rad" start="-2.5"/>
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
    <ScalarVariable name="stand.bandwidth" valueReference="52" description="Standing controller and fault hold: closed-loop bandwidth of every joint mode (the impedance is scaled by the robot's inertia)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad/s" min="0" max="300" start="35.6"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="stand.damping_ratio" valueReference="53" description="Standing controller and fault hold: damping ratio of every joint and trunk mode" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0" max="5" start="1"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="stand.rise_time" valueReference="54" description="Standing controller: duration of the smooth rise from the measured start pose to the standing pose" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.1" max="10" start="1.5"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="contact[1]" valueReference="55" description="Planned contact (1 stance, 0 swing) in force now: FR" causality="output" variability="discrete" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="contact[2]" valueReference="56" description="Planned contact (1 stance, 0 swing) in force now: FL" causality="output" variability="discrete" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="contact[3]" valueReference="57" description="Planned contact (1 stance, 0 swing) in force now: RR" causality="output" variability="discrete" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="contact[4]" valueReference="58" description="Planned contact (1 stance, 0 swing) in force now: RL" causality="output" variability="discrete" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="f_mpc[1]" valueReference="59" description="MPC ground reaction force in force now, world frame: FR x" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="f_mpc[2]" valueReference="60" description="MPC ground reaction force in force now, world frame: FR y" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="f_mpc[3]" valueReference="61" description="MPC ground reaction force in force now, world frame: FR z" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="f_mpc[4]" valueReference="62" description="MPC ground reaction force in force now, world frame: FL x" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="f_mpc[5]" valueReference="63" description="MPC ground reaction force in force now, world frame: FL y" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="f_mpc[6]" valueReference="64" description="MPC ground reaction force in force now, world frame: FL z" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="f_mpc[7]" valueReference="65" description="MPC ground reaction force in force now, world frame: RR x" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="f_mpc[8]" valueReference="66" description="MPC ground reaction force in force now, world frame: RR y" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="f_mpc[9]" valueReference="67" description="MPC ground reaction force in force now, world frame: RR z" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="f_mpc[10]" valueReference="68" description="MPC ground reaction force in force now, world frame: RL x" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="f_mpc[11]" valueReference="69" description="MPC ground reaction force in force now, world frame: RL y" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="f_mpc[12]" valueReference="70" description="MPC ground reaction force in force now, world frame: RL z" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="ref.p[1]" valueReference="71" description="Base (trunk origin) reference position from the MPC plan, world frame: x" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="ref.p[2]" valueReference="72" description="Base (trunk origin) reference position from the MPC plan, world frame: y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="ref.p[3]" valueReference="73" description="Base (trunk origin) reference position from the MPC plan, world frame: z" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="ref.v[1]" valueReference="74" description="Base (trunk origin) reference velocity from the MPC plan, world frame: x" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="ref.v[2]" valueReference="75" description="Base (trunk origin) reference velocity from the MPC plan, world frame: y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="ref.v[3]" valueReference="76" description="Base (trunk origin) reference velocity from the MPC plan, world frame: z" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="mpc.solve_time" valueReference="77" description="Wall-clock time of the last MPC solve; 0 unless report_solve_times is true (wall-clock times differ between identical runs)" causality="output" variability="discrete" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="wbc.solve_time" valueReference="78" description="Wall-clock time of the last WBC solve; 0 unless report_solve_times is true" causality="output" variability="discrete" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="mm.v[1]" valueReference="79" description="Planner speed in force now, base frame: vx" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="mm.v[2]" valueReference="80" description="Planner speed in force now, base frame: vy" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="mm.v[3]" valueReference="81" description="Planner speed in force now, base frame: wz" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="locomotion.start_delay" valueReference="82" description="Time after the rise (stand.rise_time) before the gait source starts walking" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="10" start="0.5"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="wbc.weight_base" valueReference="83" description="Whole-body QP: weight of the base (trunk) acceleration task (tunable)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0.001" max="50" start="1"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="wbc.weight_swing" valueReference="84" description="Whole-body QP: weight of the swing-foot acceleration task (tunable)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0.001" max="50" start="10"/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="wbc.weight_force" valueReference="85" description="Whole-body QP: weight of tracking the MPC's ground reaction forces (tunable)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/kg2" min="0.001" max="50" start="1"/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="load.force[1]" valueReference="86" description="External force on the trunk that the MPC estimates its model misses, at the COM, world frame (a payload shows as its weight, a constant push as itself; 0 while standing up): x" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 88 -->
    <ScalarVariable name="load.force[2]" valueReference="87" description="External force on the trunk that the MPC estimates its model misses, at the COM, world frame (a payload shows as its weight, a constant push as itself; 0 while standing up): y" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 89 -->
    <ScalarVariable name="load.force[3]" valueReference="88" description="External force on the trunk that the MPC estimates its model misses, at the COM, world frame (a payload shows as its weight, a constant push as itself; 0 while standing up): z" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 90 -->
    <ScalarVariable name="load.torque[1]" valueReference="89" description="External torque about the COM that the MPC estimates its model misses, world frame (a payload off the COM shows as its weight's moment): x" causality="output" variability="discrete" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 91 -->
    <ScalarVariable name="load.torque[2]" valueReference="90" description="External torque about the COM that the MPC estimates its model misses, world frame (a payload off the COM shows as its weight's moment): y" causality="output" variability="discrete" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 92 -->
    <ScalarVariable name="load.torque[3]" valueReference="91" description="External torque about the COM that the MPC estimates its model misses, world frame (a payload off the COM shows as its weight's moment): z" causality="output" variability="discrete" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 93 -->
    <ScalarVariable name="velocity.bias[1]" valueReference="92" description="Error of the input base.v that the planted feet's kinematics show (leg odometry), taken off base.v before the controller reads it, world frame (0 while standing up): x" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 94 -->
    <ScalarVariable name="velocity.bias[2]" valueReference="93" description="Error of the input base.v that the planted feet's kinematics show (leg odometry), taken off base.v before the controller reads it, world frame (0 while standing up): y" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 95 -->
    <ScalarVariable name="velocity.bias[3]" valueReference="94" description="Error of the input base.v that the planted feet's kinematics show (leg odometry), taken off base.v before the controller reads it, world frame (0 while standing up): z" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 96 -->
    <ScalarVariable name="robot" valueReference="0" description="Robot to control: a1, aliengo or laikago (its files are packed in resources/robots/&lt;robot&gt;.toml and .urdf)" causality="parameter" variability="fixed" initial="exact">
      <String start="a1"/>
    </ScalarVariable>
    <!-- index 97 -->
    <ScalarVariable name="gait" valueReference="1" description="Gait source after the rise: motion_matching (gaits from dog motion capture, the default), trot (fixed-period trot) or stand (hold the standing pose)" causality="parameter" variability="fixed" initial="exact">
      <String start="motion_matching"/>
    </ScalarVariable>
    <!-- index 98 -->
    <ScalarVariable name="joint_output" valueReference="2" description="Joint command between WBC solves: held (the WBC torque) or pd (WBC torque plus a joint PD on the WBC's integrated accelerations)" causality="parameter" variability="fixed" initial="exact">
      <String start="held"/>
    </ScalarVariable>
    <!-- index 99 -->
    <ScalarVariable name="qp_dump_dir" valueReference="3" description="Folder to write every MPC and WBC QP to (mpc.jsonl, wbc.jsonl; schema animal_gaits.qp_dump.v1); empty: no dumps" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <!-- index 100 -->
    <ScalarVariable name="mocap_dir" valueReference="4" description="BVH clip folder (or a database file saved by gaits database) for the motion-matching gait source; empty: the default synthetic motion packed in resources/motion/" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <!-- index 101 -->
    <ScalarVariable name="wbc_solver" valueReference="5" description="QP solver of the whole-body controller: active_set (dense Goldfarb-Idnani, the fast path) or clarabel (the reference path)" causality="parameter" variability="fixed" initial="exact">
      <String start="active_set"/>
    </ScalarVariable>
    <!-- index 102 -->
    <ScalarVariable name="mocap_manifest" valueReference="6" description="Manifest of usable frame ranges for the clips of mocap_dir (format of the MANN manifest.csv); empty: the usable locomotion frames found by the frame classifier (no lying, sitting, rearing or jumping; gaits database --report lists them)" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <!-- index 103 -->
    <ScalarVariable name="mpc_solver" valueReference="7" description="QP solver of the MPC: active_set (dual active set on the Riccati recursion of the LQ problem (the interior point takes the rare QP it cannot finish), the fast path), riccati (interior point with a Riccati recursion over the horizon) or clarabel (sparse, the reference path)" causality="parameter" variability="fixed" initial="exact">
      <String start="active_set"/>
    </ScalarVariable>
    <!-- index 104 -->
    <ScalarVariable name="mpc.status" valueReference="0" description="Status of the last MPC solve: 0 solved, 1 almost solved, 2 primal infeasible, 3 dual infeasible, 4 max iterations, 5 max time, 6 numerical error, 7 insufficient progress, 8 rejected (no stance foot), 9 non-finite, -1 not solved yet" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 105 -->
    <ScalarVariable name="mpc.iterations" valueReference="1" description="Iterations of the last MPC solve: changes of the active set (rows added or removed; 0 when no inequality is active), interior-point iterations on the riccati solver or when the active set hands a QP to it, Clarabel's on clarabel" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 106 -->
    <ScalarVariable name="wbc.status" valueReference="2" description="Status of the last WBC solve: 0 solved, 1 almost solved, 2 primal infeasible, 3 dual infeasible, 4 max iterations, 5 max time, 6 numerical error, 7 insufficient progress, 8 rejected (no stance foot), 9 non-finite, -1 not solved yet" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 107 -->
    <ScalarVariable name="wbc.iterations" valueReference="3" description="Iterations of the last WBC solve" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 108 -->
    <ScalarVariable name="fallbacks" valueReference="4" description="MPC and WBC solves that failed and used the fallback (previous plan or torques), since the last rise" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 109 -->
    <ScalarVariable name="fault" valueReference="5" description="Why the controller holds instead of walking (fmi2DoStep returns fmi2Warning while it is not 0): 0 none: inside the controller's envelope; 1 a joint is outside its URDF limits by more than 0.2 rad: damped hold, then rise again; 2 the trunk is tilted beyond the MPC's 30 degree roll/pitch bound: damped hold, then rise again; 3 no foot has been on the ground for 0.5 s (lifted or falling): damped hold, then rise again" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 110 -->
    <ScalarVariable name="report_solve_times" valueReference="0" description="Write the MPC's and WBC's wall-clock solve times to mpc.solve_time and wbc.solve_time; false (the default) writes 0, so identical runs give bit-identical outputs" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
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
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies=""/>
      <Unknown index="73" dependencies=""/>
      <Unknown index="74" dependencies=""/>
      <Unknown index="75" dependencies=""/>
      <Unknown index="76" dependencies=""/>
      <Unknown index="77" dependencies=""/>
      <Unknown index="78" dependencies=""/>
      <Unknown index="79" dependencies=""/>
      <Unknown index="80" dependencies=""/>
      <Unknown index="81" dependencies=""/>
      <Unknown index="82" dependencies=""/>
      <Unknown index="87" dependencies=""/>
      <Unknown index="88" dependencies=""/>
      <Unknown index="89" dependencies=""/>
      <Unknown index="90" dependencies=""/>
      <Unknown index="91" dependencies=""/>
      <Unknown index="92" dependencies=""/>
      <Unknown index="93" dependencies=""/>
      <Unknown index="94" dependencies=""/>
      <Unknown index="95" dependencies=""/>
      <Unknown index="104" dependencies=""/>
      <Unknown index="105" dependencies=""/>
      <Unknown index="106" dependencies=""/>
      <Unknown index="107" dependencies=""/>
      <Unknown index="108" dependencies=""/>
      <Unknown index="109" dependencies=""/>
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
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies=""/>
      <Unknown index="73" dependencies=""/>
      <Unknown index="74" dependencies=""/>
      <Unknown index="75" dependencies=""/>
      <Unknown index="76" dependencies=""/>
      <Unknown index="77" dependencies=""/>
      <Unknown index="78" dependencies=""/>
      <Unknown index="79" dependencies=""/>
      <Unknown index="80" dependencies=""/>
      <Unknown index="81" dependencies=""/>
      <Unknown index="82" dependencies=""/>
      <Unknown index="87" dependencies=""/>
      <Unknown index="88" dependencies=""/>
      <Unknown index="89" dependencies=""/>
      <Unknown index="90" dependencies=""/>
      <Unknown index="91" dependencies=""/>
      <Unknown index="92" dependencies=""/>
      <Unknown index="93" dependencies=""/>
      <Unknown index="94" dependencies=""/>
      <Unknown index="95" dependencies=""/>
      <Unknown index="104" dependencies=""/>
      <Unknown index="105" dependencies=""/>
      <Unknown index="106" dependencies=""/>
      <Unknown index="107" dependencies=""/>
      <Unknown index="108" dependencies=""/>
      <Unknown index="109" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
