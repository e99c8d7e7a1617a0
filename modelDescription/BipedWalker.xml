<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from the variable table of biped-fmu (fmu/src/variables.rs); do not edit.
     Regenerate modelDescription/BipedWalker.xml with: cargo xtask fmu, option write-model-description -->
<fmiModelDescription fmiVersion="2.0" modelName="BipedWalker" guid="{b2a80987-1b34-8154-815b-770eacaa9321}" description="Planar two-link walker with curved feet, PD hip control and a Sarsa(lambda) learning controller that recovers from step-downs (biped-rl)" author="biped-rl" version="0.1.0" generationTool="biped-fmu 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="BipedWalker" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.s">
      <BaseUnit kg="1" m="1" s="-1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="ControllerMode">
      <Enumeration>
        <Item name="pd" value="0" description="the PD controller alone"/>
        <Item name="learned" value="1" description="PD plus the learned policy, greedy"/>
        <Item name="learning" value="2" description="PD plus Sarsa(lambda) learning online"/>
        <Item name="external" value="3" description="PD plus an external set-point offset (input set_point_offset)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="TieBreak">
      <Enumeration>
        <Item name="random" value="0" description="a random tied action (the paper&apos;s reading)"/>
        <Item name="lowest_index" value="1" description="the lowest tied action"/>
        <Item name="unvisited_zero" value="2" description="a row never updated gives action 0 (PD alone), other ties random"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="AgentKind">
      <Enumeration>
        <Item name="table" value="0" description="tabular Sarsa(lambda) over the omega_dv grid (the paper&apos;s agent)"/>
        <Item name="linear" value="1" description="linear Sarsa(lambda) over tile-coded features (the paper&apos;s future work)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="ContactRule">
      <Enumeration>
        <Item name="footholds" value="0" description="faces are ignored: the floor counts only where a foot lands"/>
        <Item name="faces" value="1" description="a swing sole that passes a step-up face below its top trips"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="TrialEnd">
      <Enumeration>
        <Item name="none" value="0" description="none"/>
        <Item name="fell" value="1" description="the walker fell"/>
        <Item name="converged" value="2" description="back on the limit cycle"/>
        <Item name="truncated" value="3" description="cut at the step cap (trial_max_steps)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="FailureKind">
      <Enumeration>
        <Item name="none" value="0" description="none"/>
        <Item name="fell_forward" value="1" description="fell forward"/>
        <Item name="fell_backward" value="2" description="fell backward"/>
        <Item name="flight" value="3" description="fell in flight (the stance foot would lift off)"/>
        <Item name="tripped" value="4" description="tripped on a step-up&apos;s face"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="FailureCause">
      <Enumeration>
        <Item name="none" value="0" description="none"/>
        <Item name="stance_angle_limit" value="1" description="the stance angle passed the fall limit"/>
        <Item name="step_time_limit" value="2" description="no heel strike within the step time limit"/>
        <Item name="stance_rate_zero" value="3" description="the stance leg stopped and turned back"/>
        <Item name="negative_contact_force" value="4" description="the vertical contact force turned negative: the stance foot would leave the floor"/>
        <Item name="impact_pulls" value="5" description="the impact impulse would pull the floor"/>
        <Item name="impact_reverses" value="6" description="after the impact the new stance leg rotates backwards"/>
        <Item name="trailing_foot_stuck" value="7" description="after the impact the trailing foot would move into the floor"/>
        <Item name="scuffing" value="8" description="the swing sole passed below the floor (scuffing)"/>
        <Item name="tripped_on_face" value="9" description="the swing sole passed a step-up&apos;s face below its top"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning (always reported unless disabled by name)"/>
    <Category name="logStatusDiscard" description="Calls that return fmi2Discard, e.g. a fall with stop_on_fall (always reported unless disabled by name)"/>
    <Category name="logStatusError" description="Calls that return fmi2Error: illegal call order, bad arguments, invalid parameters (always reported unless disabled by name)"/>
    <Category name="logStatusFatal" description="Calls that return fmi2Fatal: an internal panic (always reported unless disabled by name)"/>
    <Category name="logEvents" description="Heel strikes, falls, trial ends and scheduled step-downs (debug logging)"/>
    <Category name="logCalls" description="Every FMI function call with its arguments (debug logging)"/>
    <Category name="logAll" description="All debug categories"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="20.0" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="leg_length" valueReference="0" description="Leg length from hip to sole L, m, range &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.4"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="foot_radius" valueReference="1" description="Radius of the circular foot R (&lt; leg_length), m" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.1"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="leg_mass" valueReference="2" description="Mass of one leg m, kg, range &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="leg_inertia" valueReference="3" description="Inertia of one leg about its centre of mass I, kg.m2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0.0" start="0.01"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="leg_com" valueReference="4" description="Distance c from the hip to a leg&apos;s centre of mass (≤ leg_length), m" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.05"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="hip_mass" valueReference="5" description="Point mass M_h at the hip, kg" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="slope" valueReference="6" description="Floor slope γ, positive downhill, rad, range (−0.5, 0.5)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-0.5" max="0.5" start="0.0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="gravity" valueReference="7" description="Gravitational acceleration g, m/s2, range &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.0" start="9.81"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="kp" valueReference="10" description="Proportional gain kp of the PD hip controller, N.m/rad" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" min="0.0" start="2.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="kd" valueReference="11" description="Derivative gain kd of the PD hip controller, N.m.s/rad" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" min="0.0" start="0.25"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="phi_d" valueReference="12" description="Desired hip angle φ_d (swing leg ahead), rad" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-3.0" max="3.0" start="0.5"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="phi_min" valueReference="20" description="A heel strike needs the hip angle above this, rad, range [0, 1.5)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="0.0" max="1.5" start="0.1"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="fall_angle" valueReference="21" description="Stance angle beyond which the walker has fallen forward, rad, range (0, 1.5)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="0.0" max="1.5" start="1.2"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="step_time_limit" valueReference="22" description="A step lasting longer than this has failed, s, range &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" start="3.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="rtol" valueReference="23" description="Relative tolerance of the DOP853 integrator; fmi2SetupExperiment&apos;s tolerance is not used" causality="parameter" variability="fixed" initial="exact">
      <Real min="1e-14" max="0.01" start="1e-9"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="atol" valueReference="24" description="Absolute tolerance of the integrator (rad and rad/s), range (0, 0.01]" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" max="0.01" start="1e-11"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="max_step" valueReference="25" description="Largest integrator step, s" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-6" max="1.0" start="0.05"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="alpha" valueReference="30" description="Sarsa(λ) learning rate α, range (0, 1]" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" max="1.0" start="0.3"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="gamma" valueReference="31" description="Sarsa(λ) discount factor γ per step" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" max="1.0" start="0.9"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="lambda" valueReference="32" description="Eligibility trace decay λ" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" max="1.0" start="0.5"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="epsilon" valueReference="33" description="Exploration probability ε (Max-Boltzmann); used in controller_mode 2" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" max="1.0" start="0.3"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="temperature" valueReference="34" description="Boltzmann temperature T, in reward units, range &gt; 0; used in controller_mode 2" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" start="10.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="pulse_duration" valueReference="35" description="Duration of the learning controller&apos;s set-point pulse (≤ 0: until the next heel strike), s" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" max="10.0" start="0.1"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="trigger" valueReference="36" description="The agent acts only when ω_dv exceeds this, rad/s" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.1"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="duration_min" valueReference="37" description="Second state feature (extension, with duration_bins &gt; 1): upper edge of the first step-duration bin, s, range &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" start="0.4"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="duration_step" valueReference="38" description="Second state feature: width of the middle step-duration bins, s, range &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" start="0.05"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="duration_bins" valueReference="39" description="Second state feature (extension): the last step&apos;s duration in this many bins; 1 = the paper&apos;s state (omega_dv only). The Q-table has (state_max - state_min) / state_step x duration_bins rows" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="20" start="1"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="steps_before_drop" valueReference="40" description="Heel strikes of a trial before its step-down is applied (&gt;= 1 for the first trial)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1000" start="2"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="trial_max_steps" valueReference="41" description="A trial that neither falls nor converges ends after this many steps (truncated)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="100000" start="200"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="trial_step_down" valueReference="42" description="Step-down met by every (re)started trial after steps_before_drop steps, m; 0 = none" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" max="0.5" start="0.0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="explore_trials" valueReference="43" description="While learning, exploration epsilon is set to 0 once this many trials have finished (0 = keep exploring)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" start="0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="converge_steps" valueReference="44" description="Consecutive heel strikes with |omega_dv| &lt; converge_threshold that end a trial as converged (back on the limit cycle)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="1000" start="10"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="converge_threshold" valueReference="45" description="A trial converges after consecutive steps with |ω_dv| below this, rad/s, range &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" start="0.1"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="state_step" valueReference="46" description="Width of the omega_dv intervals of the agent&apos;s state over [state_min, state_max] (the paper: 0.1, 40 intervals; the recommended policy: 0.25, 16); a policy file must have as many rows, rad/s, range &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" start="0.25"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="controller_mode" valueReference="50" description="Which controller drives the hip set-point (pd, learned greedy policy, learning online with Sarsa(lambda), external set-point from input set_point_offset)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="ControllerMode" min="0" max="3" start="0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="seed" valueReference="51" description="Seed of every random draw (exploration, greedy tie-breaks)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="2147483647" start="1"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="passive" valueReference="52" description="No hip torque at all (passive dynamic walking, e.g. down a slope)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="scuff_is_failure" valueReference="53" description="Count the swing sole passing below the floor mid-swing (scuffing) as a fall" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="restart_after_fall" valueReference="54" description="After a fall start a new trial on the limit cycle (trial_count increases); excludes stop_on_fall" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="stop_on_fall" valueReference="55" description="A fall stops the simulation: fmi2DoStep returns fmi2Discard and fmi2GetBooleanStatus(fmi2Terminated) is true" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="policy_file" valueReference="56" description="Policy JSON, a Q-table (agent_kind table) or linear weights (agent_kind linear), absolute or relative to the FMU resources; empty: resources/policy.json in mode 1 (a Q-table), a zero table or zero weights in mode 2" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="end_trials" valueReference="57" description="Trials end on convergence and at trial_max_steps in every controller_mode (default: only in mode 2); trial_end tells how each ended and a new trial starts on the limit cycle" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="stop_at_heel_strike" valueReference="58" description="fmi2DoStep returns early right after the next heel strike or fall: fmi2Discard with fmi2GetRealStatus(fmi2LastSuccessfulTime) = its exact time, the outputs hold that step&apos;s omega_dv, last_reward and trial_end, and the FMU stays in StepComplete so the next fmi2DoStep starts there (FMI 3 early return in FMI 2 terms). One call per walking step" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="step_down_1_position" valueReference="60" description="Position of a terrain edge along the walk (x of the landing foot), m; terrain slot 1, unused while its height is 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="1.0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="step_down_1_height" valueReference="61" description="How much lower the floor is beyond a terrain edge, m; terrain slot 1 (0 = slot unused)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" max="0.5" start="0.0"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="step_down_2_position" valueReference="62" description="Position of a terrain edge along the walk (x of the landing foot), m; terrain slot 2, unused while its height is 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="2.0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="step_down_2_height" valueReference="63" description="How much lower the floor is beyond a terrain edge, m; terrain slot 2 (0 = slot unused)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" max="0.5" start="0.0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="step_down_3_position" valueReference="64" description="Position of a terrain edge along the walk (x of the landing foot), m; terrain slot 3, unused while its height is 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="3.0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="step_down_3_height" valueReference="65" description="How much lower the floor is beyond a terrain edge, m; terrain slot 3 (0 = slot unused)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" max="0.5" start="0.0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="step_down_4_position" valueReference="66" description="Position of a terrain edge along the walk (x of the landing foot), m; terrain slot 4, unused while its height is 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="4.0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="step_down_4_height" valueReference="67" description="How much lower the floor is beyond a terrain edge, m; terrain slot 4 (0 = slot unused)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" max="0.5" start="0.0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="converged_walks_on" valueReference="70" description="A trial&apos;s return to the limit cycle is worth walking on along the nominal gait (target r + gamma^n c/(1 - gamma)) to the pending action; false: a terminal transition (target r), the paper&apos;s reading" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="truncation_bootstraps" valueReference="71" description="A trial cut by trial_max_steps is truncated, not terminated: the pending action bootstraps from the current state&apos;s value; false: terminal" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="chain_untriggered" valueReference="72" description="Heel strikes at which the agent is not triggered are chained into the pending transition as one semi-Markov step (sum of gamma^j r_j, bootstrap gamma^n); false: skipped, the paper&apos;s reading" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="episode_per_drop" valueReference="73" description="With several drops per trial, each drop starts a learning episode (the pending action is bootstrapped when the next drop comes); false: the trial is one episode" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="reward_absolute_deviation" valueReference="74" description="The step reward charges |omega_dv| instead of omega_dv (paper eq. 5: signed)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="tie_break" valueReference="75" description="How greedy ties between actions are broken" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="TieBreak" min="0" max="2" start="0"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="agent_kind" valueReference="76" description="Which agent learns and acts in controller_modes 1 and 2: the Q-table (policy_file a biped-rl/q-table) or linear Sarsa(lambda) over tile-coded features (policy_file a biped-rl/linear-weights)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="AgentKind" min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="tilings" valueReference="77" description="Offset tilings of the linear agent&apos;s tile coder, a power of two; the step size is alpha / tilings" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="64" start="8"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="hash_size" valueReference="78" description="Hash the linear agent&apos;s tile indices into this many weights per action (0: dense, no hashing)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="16777216" start="0"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="width_omega_dv" valueReference="79" description="Tile width of the feature omega_dv, rad/s, range &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" start="0.6"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="width_step_duration" valueReference="80" description="Tile width of the feature step_duration, s, range &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" start="0.2"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="width_stance_angle" valueReference="81" description="Tile width of the feature stance_angle, rad, range &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="0.0" start="0.1"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="width_inter_leg_angle" valueReference="82" description="Tile width of the feature inter_leg_angle, rad, range &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="0.0" start="0.2"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="width_hip_rate" valueReference="83" description="Tile width of the feature hip_rate, rad/s, range &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" start="0.5"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="floor_profile" valueReference="84" description="Floor profile JSON (biped-rl/floor: segments of start, rise and slope), absolute or relative to the FMU resources; read and checked when it is set (a bad profile is an error naming its field and changes nothing); empty: a level floor. The step_down_&lt;k&gt; slots are added onto it" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="contact_rule" valueReference="85" description="What a step-up&apos;s vertical face does to the swing foot: footholds (ignored: the floor counts only where a foot lands) or faces (a swing sole passing a face below its top trips, failure_kind tripped)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="ContactRule" min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="set_point_offset" valueReference="100" description="Offset added to the hip set-point phi_d; used in controller_mode 3 only, rad" causality="input" variability="continuous">
      <Real unit="rad" min="-3.0" max="3.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="step_down_height" valueReference="101" description="Step-down under the next landing foot: a change to a value &gt; 0 (seen at the start of a doStep) lowers the floor at the next heel strike, m" causality="input" variability="discrete">
      <Real unit="m" min="0.0" max="0.5" start="0.0"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="step_action" valueReference="102" description="Set-point pulse phi_act of the step that starts at the heel strike where fmi2DoStep stopped (controller_mode 3 with stop_at_heel_strike): applied from that heel strike for pulse_duration and charged in that step&apos;s reward 5 - phi_act - omega_dv by the core&apos;s trial state machine; read at the start of each fmi2DoStep that begins at a heel strike, rad" causality="input" variability="discrete">
      <Real unit="rad" min="-3.0" max="3.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="floor_step" valueReference="103" description="Floor step under the next landing foot (&gt; 0 a step-up, &lt; 0 a step-down): a change to a non-zero value (seen at the start of a doStep) changes the floor at the next heel strike, m" causality="input" variability="discrete">
      <Real unit="m" min="-0.5" max="0.5" start="0.0"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="push_off" valueReference="104" description="Push-off impulse along the trailing leg just before each heel strike (extension; 0: none), until changed; a learning controller with learning.actuator push_off sets it at each heel strike, N.s" causality="input" variability="discrete">
      <Real unit="N.s" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="q1" valueReference="200" description="Stance leg angle from the floor normal, rad" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="q2" valueReference="201" description="Swing leg angle from the floor normal, rad" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="q1d" valueReference="202" description="Stance leg angular rate, rad/s" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="q2d" valueReference="203" description="Swing leg angular rate, rad/s" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="hip_angle" valueReference="204" description="Hip angle phi_r = q1 - q2 (swing leg ahead &gt; 0), rad" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="hip_torque" valueReference="205" description="Hip torque of the PD controller, N.m" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="hip_x" valueReference="206" description="Hip position along the walk, m" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="hip_y" valueReference="207" description="Hip height, m" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="stance_foot_x" valueReference="208" description="Stance sole point x, m" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="stance_foot_y" valueReference="209" description="Stance sole point y, m" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="swing_foot_x" valueReference="210" description="Swing sole point x, m" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="swing_foot_y" valueReference="211" description="Swing sole point y, m" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="step_count" valueReference="212" description="Heel strikes in the current trial" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="trial_count" valueReference="213" description="Trials started so far (1 for the first; restarts after falls or, in mode 2, after a trial ends)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="fallen" valueReference="214" description="The walker lies fallen (a fall is an output, not an FMI error, unless stop_on_fall)" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 88 -->
    <ScalarVariable name="omega_dv" valueReference="215" description="omega_dv at the last heel strike: q1d after impact minus its nominal value, rad/s" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 89 -->
    <ScalarVariable name="phi_act" valueReference="216" description="Set-point pulse of the learning controller in effect now, rad" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 90 -->
    <ScalarVariable name="last_reward" valueReference="217" description="Reward of the last step (5 - phi_act(k-1) - omega_dv(k); -100 on a fall), also when that step ended a trial" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 91 -->
    <ScalarVariable name="trial_average_reward" valueReference="218" description="Average reward per step of the last finished trial (0 before)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 92 -->
    <ScalarVariable name="energy" valueReference="219" description="Mechanical energy (kinetic + potential), J" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 93 -->
    <ScalarVariable name="stance_leg" valueReference="220" description="Physical leg (0 or 1) in stance; flips at each heel strike (for drawing)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 94 -->
    <ScalarVariable name="trial_end" valueReference="221" description="How the last finished trial ended (core trial state machine; none before the first)" causality="output" variability="discrete" initial="calculated">
      <Enumeration declaredType="TrialEnd" min="0" max="3"/>
    </ScalarVariable>
    <!-- index 95 -->
    <ScalarVariable name="last_heel_strike_time" valueReference="222" description="Exact time of the last heel strike, s (0: the walk starts just after a heel strike at t = 0)" causality="output" variability="discrete" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 96 -->
    <ScalarVariable name="heel_strike_count" valueReference="223" description="Heel strikes since the start, over all trials" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 97 -->
    <ScalarVariable name="trial_steps_done" valueReference="224" description="Steps (rewards, the failure included) of the last finished trial (0 before)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 98 -->
    <ScalarVariable name="failure_kind" valueReference="225" description="How the walker lying fallen fell (none while it walks)" causality="output" variability="discrete" initial="calculated">
      <Enumeration declaredType="FailureKind" min="0" max="4"/>
    </ScalarVariable>
    <!-- index 99 -->
    <ScalarVariable name="failure_cause" valueReference="226" description="What was detected when the walker lying fallen fell (none while it walks)" causality="output" variability="discrete" initial="calculated">
      <Enumeration declaredType="FailureCause" min="0" max="9"/>
    </ScalarVariable>
    <!-- index 100 -->
    <ScalarVariable name="floor_height" valueReference="227" description="Height of the floor under the hip, m (slope frame; a scheduled floor step not yet landed is not counted)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 101 -->
    <ScalarVariable name="floor_slope" valueReference="228" description="Slope of the floor segment under the hip relative to the parameter slope, rad, positive downhill" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
      <Unknown index="90"/>
      <Unknown index="91"/>
      <Unknown index="92"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
      <Unknown index="100"/>
      <Unknown index="101"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
      <Unknown index="90"/>
      <Unknown index="91"/>
      <Unknown index="92"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
      <Unknown index="100"/>
      <Unknown index="101"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
