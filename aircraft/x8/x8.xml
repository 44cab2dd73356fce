<?xml version="1.0"?>
<!--
  Skywalker X8 flying wing for skysweep (JSBSim 1.3 format).

  Sources, by group (full references in README.md next to this file):
  [G18]  K. Gryte, R. Hann, M. Alam, J. Rohac, T. A. Johansen, T. I. Fossen, "Aerodynamic
         modeling of the Skywalker X8 Fixed-Wing Unmanned Aerial Vehicle", ICUAS 2018,
         with the parameter set published beside it (x8_param.mat in github.com/krisgry/x8,
         whose README lists the changes from the paper: C_m_alpha = -0.4629, C_m_0 = 0.0227,
         C_m_delta_e = -0.2292 fitted to flight tests, C_n_r x 6, C_l0 = C_n0 = C_Y0 = 0).
  [BM12] R. W. Beard, T. W. McLain, "Small Unmanned Aircraft: Theory and Practice",
         Princeton 2012, eq. 4.9 to 4.10 (stall blending of lift to a flat plate).
  [APC]  APC Propellers PER3_18x8E.dat performance data, as carried by the JSBSim wheel
         (engine/APC_18x8E.xml); used here for a 14 in propeller of the same shape.
  [D07]  M. Drela, "First-Order DC Electric Motor Model", MIT 2007 (the motor model that
         JSBSim's brushless_dc_motor implements).
  [ours] assumptions of this model, each one stated where it is used.

  Frames: JSBSim structural frame (x aft, y right, z up, metres from the nose).
  Control surfaces: two elevons mixed from fcs/elevator-cmd-norm and fcs/aileron-cmd-norm.
  Each elevon is a servo with a 10 /s (normalised) rate limit. A positive elevator command is
  trailing edge down (nose down), a positive aileron command rolls right. There is no rudder;
  fcs/rudder-cmd-norm is read by nothing that produces a force.
-->
<fdm_config name="x8" version="2.0" release="BETA">
  <fileheader>
    <author>skysweep (aircraft helper)</author>
    <description>Skywalker X8 flying wing, aerodynamics of Gryte et al. 2018</description>
  </fileheader>

  <!-- Geometry [G18]: S = 0.75 m2, b = 2.1 m, c = 0.3571 m. Reference point = CG, because the
       [G18] moment coefficients are about the CG (r_cg = 0 in x8_param.mat). -->
  <metrics>
    <wingarea unit="M2"> 0.75 </wingarea>
    <wingspan unit="M"> 2.1 </wingspan>
    <chord unit="M"> 0.3571 </chord>
    <htailarea unit="M2"> 0.0 </htailarea>
    <htailarm unit="M"> 0.0 </htailarm>
    <vtailarea unit="M2"> 0.0 </vtailarea>
    <vtailarm unit="M"> 0.0 </vtailarm>
    <location name="AERORP" unit="M"> <x> 0.45 </x> <y> 0.0 </y> <z> 0.0 </z> </location>
    <location name="EYEPOINT" unit="M"> <x> 0.10 </x> <y> 0.0 </y> <z> 0.0 </z> </location>
    <location name="VRP" unit="M"> <x> 0.45 </x> <y> 0.0 </y> <z> 0.0 </z> </location>
  </metrics>

  <!-- Mass and inertia [G18] (x8_param.mat): m = 3.364 kg, Jx = 1.229, Jy = 0.1702,
       Jz = 0.8808, Jxz = 0.9343 kg m2 (Jxz = integral of x z dm in body axes, the
       Beard and McLain convention, hence negated_crossproduct_inertia="false").
       The authors call these inertias "based on very rough initial tests". -->
  <mass_balance negated_crossproduct_inertia="false">
    <ixx unit="KG*M2"> 1.229 </ixx>
    <iyy unit="KG*M2"> 0.1702 </iyy>
    <izz unit="KG*M2"> 0.8808 </izz>
    <ixy unit="KG*M2"> 0.0 </ixy>
    <ixz unit="KG*M2"> 0.9343 </ixz>
    <iyz unit="KG*M2"> 0.0 </iyz>
    <emptywt unit="KG"> 3.364 </emptywt>
    <location name="CG" unit="M"> <x> 0.45 </x> <y> 0.0 </y> <z> 0.0 </z> </location>
  </mass_balance>

  <!-- Ground contact [ours]: a belly-landed foam wing. Four skid points (nose, wing tips,
       tail) with a spring that carries the weight at about 1 cm of compression. Used for
       crash detection only; the plant never starts on the ground. -->
  <ground_reactions>
    <contact type="STRUCTURE" name="NOSE">
      <location unit="M"> <x> 0.00 </x> <y> 0.0 </y> <z> -0.08 </z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 3000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 100 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="LEFT_TIP">
      <location unit="M"> <x> 0.80 </x> <y> -1.05 </y> <z> 0.0 </z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 3000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 100 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="RIGHT_TIP">
      <location unit="M"> <x> 0.80 </x> <y> 1.05 </y> <z> 0.0 </z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 3000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 100 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="TAIL">
      <location unit="M"> <x> 0.90 </x> <y> 0.0 </y> <z> -0.08 </z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 3000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 100 </damping_coeff>
    </contact>
  </ground_reactions>

  <!-- Propeller gyroscopic moment, corrected [ours]. JSBSim adds the rotor's gyroscopic moment
       omega_body x H, H = I_p Omega along the body x axis (FGPropeller), with the propeller's
       I_p = 2.5e-3 kg m2 of engine/x8_prop14.xml: five times the real rotor's 5e-4, raised so
       that JSBSim's trim converges. These two body moments take the excess Delta I = 2.0e-3 kg m2
       back out, -(omega x Delta I Omega e_x) = (0, -r, +q) Delta I Omega, so the airframe feels
       the real rotor's gyroscopic moment while the spin dynamics keep the trim's inertia. -->
  <external_reactions>
    <moment name="propeller-gyro-pitch" frame="BODY" unit="LBSFT">
      <direction> <x> 0.0 </x> <y> 1.0 </y> <z> 0.0 </z> </direction>
    </moment>
    <moment name="propeller-gyro-yaw" frame="BODY" unit="LBSFT">
      <direction> <x> 0.0 </x> <y> 0.0 </y> <z> 1.0 </z> </direction>
    </moment>
  </external_reactions>

  <!-- Propulsion: one pusher motor [D07, ours] driving a 14 in propeller [APC, ours], on the
       body x axis through the CG (no thrust pitching moment). -->
  <propulsion>
    <engine file="x8_motor">
      <feed>0</feed>
      <thruster file="x8_prop14">
        <sense> 1 </sense>
        <location unit="M"> <x> 0.95 </x> <y> 0.0 </y> <z> 0.0 </z> </location>
        <orient unit="DEG"> <roll> 0.0 </roll> <pitch> 0.0 </pitch> <yaw> 0.0 </yaw> </orient>
      </thruster>
    </engine>
    <!-- The electric motor needs no fuel, but JSBSim wants a tank to feed from. -->
    <tank type="FUEL">
      <location unit="M"> <x> 0.45 </x> <y> 0.0 </y> <z> 0.0 </z> </location>
      <capacity unit="KG"> 0.0001 </capacity>
      <contents unit="KG"> 0.0001 </contents>
    </tank>
  </propulsion>

  <!-- Flight controls [ours]: elevon mixing. Left elevon = elevator + aileron, right elevon =
       elevator - aileron (each positive trailing edge down), each clipped to [-1, 1] and
       moved by a servo rate-limited to 10 /s (normalised; about 300 deg/s of surface).
       Full deflection is 30 deg [ours]. The virtual deflections of [G18] follow as
       delta_e = (left + right) / 2 and delta_a = (left - right) / 2, in radians. -->
  <!-- The autopilot's inner attitude loops [ours], run here at the FDM rate when the harness
       sets ap/attitude-loops-on (sim.flight.jsbsim_plant.JSBSimPlant.fly_attitude): the laws of
       sim.flight.autopilot.inner_loops (PX4-style roll PI + rate damping, pitch angle -> rate
       cascade with turn compensation, washed-out yaw damper; Beard and McLain 2012 sec. 6.1),
       the same equations and anti-windup, the gains written by the harness from
       InnerLoopParams. The guidance (L1, TECS) sets ap/roll-cmd-rad, ap/pitch-cmd-rad,
       ap/airspeed-mps and fcs/throttle-cmd-norm at its own, slower rate (issue 22). The
       integrators and the washout's low pass read their own last value (Euler steps of
       simulation/dt, as the Python loops step). Off, the channel does not run and the surfaces
       are the harness's fcs/*-cmd-norm. -->
  <flight_control name="x8_fcs">
    <property value="0.0"> ap/attitude-loops-on </property>
    <property value="0.0"> ap/roll-cmd-rad </property>
    <property value="0.0"> ap/pitch-cmd-rad </property>
    <property value="1.0"> ap/airspeed-mps </property>
    <property value="0.0"> ap/roll-kp-per-rad </property>
    <property value="0.0"> ap/roll-ki-per-rad-s </property>
    <property value="0.0"> ap/roll-kd-per-radps </property>
    <property value="0.0"> ap/roll-i-max-norm </property>
    <property value="1.0"> ap/pitch-tau-s </property>
    <property value="0.0"> ap/pitch-q-max-radps </property>
    <property value="0.0"> ap/pitch-kff-per-radps </property>
    <property value="0.0"> ap/pitch-kq-per-radps </property>
    <property value="0.0"> ap/pitch-ki-per-rad </property>
    <property value="0.0"> ap/pitch-i-max-norm </property>
    <property value="0.0"> ap/elevator-trim-norm </property>
    <property value="0.0"> ap/turn-compensation </property>
    <property value="1.0"> ap/airspeed-min-mps </property>
    <property value="0.0"> ap/yaw-kr-per-radps </property>
    <property value="1.0"> ap/yaw-washout-tau-s </property>
    <channel name="AttitudeLoops" execute="ap/attitude-loops-on">
      <fcs_function name="ap/aileron-norm">
        <function>
          <sum><product><property>ap/roll-kp-per-rad</property><difference><property>ap/roll-cmd-rad</property><property>attitude/phi-rad</property></difference></product><property>ap/roll-i-norm</property><product><value>-1</value><property>ap/roll-kd-per-radps</property><property>velocities/p-rad_sec</property></product></sum>
        </function>
        <clipto><min> -1 </min><max> 1 </max></clipto>
        <output> fcs/aileron-cmd-norm </output>
      </fcs_function>
      <fcs_function name="ap/roll-i-norm">
        <function>
          <ifthen><or><and><ge><property>ap/aileron-norm</property><value>1</value></ge><gt><product><property>ap/roll-ki-per-rad-s</property><difference><property>ap/roll-cmd-rad</property><property>attitude/phi-rad</property></difference><property>simulation/dt</property></product><value>0</value></gt></and><and><le><property>ap/aileron-norm</property><value>-1</value></le><lt><product><property>ap/roll-ki-per-rad-s</property><difference><property>ap/roll-cmd-rad</property><property>attitude/phi-rad</property></difference><property>simulation/dt</property></product><value>0</value></lt></and></or><property>ap/roll-i-norm</property><max><product><value>-1</value><property>ap/roll-i-max-norm</property></product><min><property>ap/roll-i-max-norm</property><sum><property>ap/roll-i-norm</property><product><property>ap/roll-ki-per-rad-s</property><difference><property>ap/roll-cmd-rad</property><property>attitude/phi-rad</property></difference><property>simulation/dt</property></product></sum></min></max></ifthen>
        </function>
      </fcs_function>
      <fcs_function name="ap/q-cmd-radps">
        <function>
          <max><product><value>-1</value><property>ap/pitch-q-max-radps</property></product><min><property>ap/pitch-q-max-radps</property><sum><quotient><product><cos><max><value>-1.3962634015954636</value><min><value>1.3962634015954636</value><property>attitude/phi-rad</property></min></max></cos><difference><property>ap/pitch-cmd-rad</property><property>attitude/theta-rad</property></difference></product><property>ap/pitch-tau-s</property></quotient><product><property>ap/turn-compensation</property><cos><property>attitude/theta-rad</property></cos><sin><max><value>-1.3962634015954636</value><min><value>1.3962634015954636</value><property>attitude/phi-rad</property></min></max></sin><quotient><product><value>9.80665</value><tan><max><value>-1.3962634015954636</value><min><value>1.3962634015954636</value><property>attitude/phi-rad</property></min></max></tan></product><max><property>ap/airspeed-min-mps</property><property>ap/airspeed-mps</property></max></quotient></product></sum></min></max>
        </function>
      </fcs_function>
      <fcs_function name="ap/elevator-norm">
        <function>
          <difference><property>ap/elevator-trim-norm</property><sum><product><property>ap/pitch-kff-per-radps</property><property>ap/q-cmd-radps</property></product><product><property>ap/pitch-kq-per-radps</property><difference><property>ap/q-cmd-radps</property><property>velocities/q-rad_sec</property></difference></product><property>ap/pitch-i-norm</property></sum></difference>
        </function>
        <clipto><min> -1 </min><max> 1 </max></clipto>
        <output> fcs/elevator-cmd-norm </output>
      </fcs_function>
      <fcs_function name="ap/pitch-i-norm">
        <function>
          <ifthen><or><and><le><property>ap/elevator-norm</property><value>-1</value></le><gt><product><property>ap/pitch-ki-per-rad</property><difference><property>ap/q-cmd-radps</property><property>velocities/q-rad_sec</property></difference><property>simulation/dt</property></product><value>0</value></gt></and><and><ge><property>ap/elevator-norm</property><value>1</value></ge><lt><product><property>ap/pitch-ki-per-rad</property><difference><property>ap/q-cmd-radps</property><property>velocities/q-rad_sec</property></difference><property>simulation/dt</property></product><value>0</value></lt></and></or><property>ap/pitch-i-norm</property><max><product><value>-1</value><property>ap/pitch-i-max-norm</property></product><min><property>ap/pitch-i-max-norm</property><sum><property>ap/pitch-i-norm</property><product><property>ap/pitch-ki-per-rad</property><difference><property>ap/q-cmd-radps</property><property>velocities/q-rad_sec</property></difference><property>simulation/dt</property></product></sum></min></max></ifthen>
        </function>
      </fcs_function>
      <fcs_function name="ap/r-lp-radps">
        <function>
          <sum><property>ap/r-lp-radps</property><product><quotient><property>simulation/dt</property><sum><property>ap/yaw-washout-tau-s</property><property>simulation/dt</property></sum></quotient><difference><property>velocities/r-rad_sec</property><property>ap/r-lp-radps</property></difference></product></sum>
        </function>
      </fcs_function>
      <fcs_function name="ap/rudder-norm">
        <function>
          <product><property>ap/yaw-kr-per-radps</property><difference><property>velocities/r-rad_sec</property><property>ap/r-lp-radps</property></difference></product>
        </function>
        <clipto><min> -1 </min><max> 1 </max></clipto>
        <output> fcs/rudder-cmd-norm </output>
      </fcs_function>
    </channel>
    <channel name="Elevons">
      <!-- JSBSim's trim routine moves fcs/pitch-trim-cmd-norm; the plant folds it back into
           the elevator command after trimming, so it is 0 in flight. -->
      <summer name="fcs/pitch-sum-norm">
        <input> fcs/elevator-cmd-norm </input>
        <input> fcs/pitch-trim-cmd-norm </input>
      </summer>
      <summer name="fcs/elevon-left-cmd-norm">
        <input> fcs/pitch-sum-norm </input>
        <input> fcs/aileron-cmd-norm </input>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </summer>
      <summer name="fcs/elevon-right-cmd-norm">
        <input> fcs/pitch-sum-norm </input>
        <input> -fcs/aileron-cmd-norm </input>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </summer>
      <actuator name="fcs/elevon-left-pos-norm">
        <input> fcs/elevon-left-cmd-norm </input>
        <rate_limit> 10.0 </rate_limit>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </actuator>
      <actuator name="fcs/elevon-right-pos-norm">
        <input> fcs/elevon-right-cmd-norm </input>
        <rate_limit> 10.0 </rate_limit>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </actuator>
      <fcs_function name="fcs/elevator-pos-rad">
        <function>
          <product>
            <value> 0.2617994 </value>  <!-- 0.5 * 30 deg in rad -->
            <sum>
              <property> fcs/elevon-left-pos-norm </property>
              <property> fcs/elevon-right-pos-norm </property>
            </sum>
          </product>
        </function>
      </fcs_function>
      <fcs_function name="fcs/aileron-pos-rad">
        <function>
          <product>
            <value> 0.2617994 </value>
            <difference>
              <property> fcs/elevon-left-pos-norm </property>
              <property> fcs/elevon-right-pos-norm </property>
            </difference>
          </product>
        </function>
      </fcs_function>
    </channel>
    <channel name="PropellerGyro">
      <!-- Delta I Omega in N m s: 2.0e-3 kg m2 * rpm * 2 pi / 60, over 1.3558179 N m per lbf ft -->
      <fcs_function name="fcs/propeller-excess-momentum-lbsft-s">
        <function>
          <product>
            <value> 1.544747e-04 </value>
            <property> propulsion/engine/propeller-rpm </property>
          </product>
        </function>
      </fcs_function>
      <fcs_function name="fcs/propeller-gyro-pitch-lbsft">
        <function>
          <product>
            <value> -1 </value>
            <property> velocities/r-rad_sec </property>
            <property> fcs/propeller-excess-momentum-lbsft-s </property>
          </product>
        </function>
        <output> external_reactions/propeller-gyro-pitch/magnitude-lbsft </output>
      </fcs_function>
      <fcs_function name="fcs/propeller-gyro-yaw-lbsft">
        <function>
          <product>
            <value> 1 </value>
            <property> velocities/q-rad_sec </property>
            <property> fcs/propeller-excess-momentum-lbsft-s </property>
          </product>
        </function>
        <output> external_reactions/propeller-gyro-yaw/magnitude-lbsft </output>
      </fcs_function>
    </channel>
  </flight_control>

  <!-- Aerodynamics [G18], the model of their eq. (2) to (7): forces in wind axes, moments in
       body axes, rate terms non-dimensionalised with b/(2V) and c/(2V); deflections in rad.
       Coefficient values are those of x8_param.mat (see the header). -->
  <aerodynamics>
    <!-- Alpha range searched by JSBSim's trim [ours]: the attached-flow branch below the
         C_L peak at 9.7 deg. -->
    <alphalimits unit="DEG">
      <min> -10.0 </min>
      <max> 9.5 </max>
    </alphalimits>
    <axis name="LIFT">
      <!-- Static lift: C_L0 + C_La alpha [G18], blended to a flat plate 2 sign(a) sin^2(a)
           cos(a) by sigma(alpha) of [BM12] eq. 4.10 with M = 50 and alpha_0 = 12 deg [ours:
           the [G18] linear model has no stall]. Peak C_L = 0.68 at alpha = 9.7 deg. -->
      <function name="aero/force/lift_alpha">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <table>
            <independentVar lookup="row"> aero/alpha-rad </independentVar>
            <tableData>
             -0.600   -0.5263
             -0.550   -0.4658
             -0.500   -0.4034
             -0.450   -0.3407
             -0.400   -0.2794
             -0.350   -0.2219
             -0.300   -0.1770
             -0.290   -0.1728
             -0.280   -0.1722
             -0.270   -0.1769
             -0.260   -0.1891
             -0.250   -0.2116
             -0.240   -0.2468
             -0.230   -0.2953
             -0.220   -0.3544
             -0.210   -0.4166
             -0.200   -0.4715
             -0.190   -0.5105
             -0.180   -0.5298
             -0.170   -0.5307
             -0.160   -0.5171
             -0.150   -0.4933
             -0.140   -0.4629
             -0.130   -0.4285
             -0.120   -0.3916
             -0.110   -0.3532
             -0.100   -0.3141
             -0.090   -0.2744
             -0.080   -0.2345
             -0.070   -0.1945
             -0.060   -0.1544
             -0.050   -0.1142
             -0.040   -0.0741
             -0.030   -0.0339
             -0.020    0.0063
             -0.010    0.0465
              0.000    0.0867
              0.010    0.1269
              0.020    0.1671
              0.030    0.2073
              0.040    0.2475
              0.050    0.2877
              0.060    0.3278
              0.070    0.3678
              0.080    0.4078
              0.090    0.4475
              0.100    0.4868
              0.110    0.5255
              0.120    0.5631
              0.130    0.5987
              0.140    0.6312
              0.150    0.6583
              0.160    0.6771
              0.170    0.6830
              0.180    0.6709
              0.190    0.6363
              0.200    0.5783
              0.210    0.5021
              0.220    0.4188
              0.230    0.3410
              0.240    0.2777
              0.250    0.2318
              0.260    0.2020
              0.270    0.1849
              0.280    0.1772
              0.290    0.1759
              0.300    0.1789
              0.350    0.2220
              0.400    0.2795
              0.450    0.3407
              0.500    0.4034
              0.550    0.4658
              0.600    0.5263
              0.650    0.5831
              0.700    0.6348
              0.750    0.6799
              0.800    0.7171
              0.850    0.7450
              0.900    0.7628
            </tableData>
          </table>
        </product>
      </function>
      <!-- C_Lq = 3.87 [G18] -->
      <function name="aero/force/lift_q">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> aero/ci2vel </property>
          <property> velocities/q-aero-rad_sec </property>
          <value> 3.87 </value>
        </product>
      </function>
      <!-- C_Lde = 0.2781 [G18] -->
      <function name="aero/force/lift_de">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> fcs/elevator-pos-rad </property>
          <value> 0.2780736 </value>
        </product>
      </function>
    </axis>

    <axis name="DRAG">
      <!-- Static drag: C_D0 + C_Da1 alpha + C_Da2 alpha^2 [G18] (0.0197, 0.0791, 1.0555),
           blended by the same sigma to C_D0 + 2 sin^2(alpha) [ours, flat plate]. -->
      <function name="aero/force/drag_alpha">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <table>
            <independentVar lookup="row"> aero/alpha-rad </independentVar>
            <tableData>
             -0.600    0.6573
             -0.550    0.5661
             -0.500    0.4794
             -0.450    0.3981
             -0.400    0.3230
             -0.350    0.2547
             -0.300    0.1933
             -0.290    0.1815
             -0.280    0.1698
             -0.270    0.1580
             -0.260    0.1459
             -0.250    0.1333
             -0.240    0.1200
             -0.230    0.1062
             -0.220    0.0921
             -0.210    0.0785
             -0.200    0.0663
             -0.190    0.0560
             -0.180    0.0479
             -0.170    0.0417
             -0.160    0.0369
             -0.150    0.0332
             -0.140    0.0302
             -0.130    0.0277
             -0.120    0.0257
             -0.110    0.0239
             -0.100    0.0224
             -0.090    0.0212
             -0.080    0.0201
             -0.070    0.0193
             -0.060    0.0188
             -0.050    0.0184
             -0.040    0.0182
             -0.030    0.0183
             -0.020    0.0185
             -0.010    0.0190
              0.000    0.0197
              0.010    0.0206
              0.020    0.0217
              0.030    0.0230
              0.040    0.0246
              0.050    0.0263
              0.060    0.0282
              0.070    0.0304
              0.080    0.0328
              0.090    0.0354
              0.100    0.0382
              0.110    0.0412
              0.120    0.0444
              0.130    0.0479
              0.140    0.0517
              0.150    0.0558
              0.160    0.0602
              0.170    0.0653
              0.180    0.0711
              0.190    0.0778
              0.200    0.0858
              0.210    0.0949
              0.220    0.1050
              0.230    0.1158
              0.240    0.1268
              0.250    0.1379
              0.260    0.1489
              0.270    0.1600
              0.280    0.1711
              0.290    0.1823
              0.300    0.1938
              0.350    0.2548
              0.400    0.3230
              0.450    0.3981
              0.500    0.4794
              0.550    0.5661
              0.600    0.6573
              0.650    0.7522
              0.700    0.8497
              0.750    0.9490
              0.800    1.0489
              0.850    1.1485
              0.900    1.2469
            </tableData>
          </table>
        </product>
      </function>
      <!-- C_Db1 beta + C_Db2 beta^2 = -0.00584 beta + 0.1478 beta^2 [G18] -->
      <function name="aero/force/drag_beta">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <sum>
            <product> <value> -0.005842980 </value> <property> aero/beta-rad </property> </product>
            <product>
              <value> 0.147811931 </value>
              <property> aero/beta-rad </property>
              <property> aero/beta-rad </property>
            </product>
          </sum>
        </product>
      </function>
      <!-- C_Dde delta_e^2 = 0.0633 delta_e^2 [G18] (quadratic, as in their forces.m) -->
      <function name="aero/force/drag_de">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> fcs/elevator-pos-rad </property>
          <property> fcs/elevator-pos-rad </property>
          <value> 0.063347397 </value>
        </product>
      </function>
    </axis>

    <axis name="SIDE">
      <!-- C_Yb = -0.2239, C_Yp = -0.1374, C_Yr = 0.0839, C_Yda = 0.0433 [G18] -->
      <function name="aero/force/side">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <sum>
            <product> <value> -0.223872157 </value> <property> aero/beta-rad </property> </product>
            <product>
              <value> -0.137355053 </value>
              <property> aero/bi2vel </property>
              <property> velocities/p-aero-rad_sec </property>
            </product>
            <product>
              <value> 0.083868768 </value>
              <property> aero/bi2vel </property>
              <property> velocities/r-aero-rad_sec </property>
            </product>
            <product> <value> 0.043276403 </value> <property> fcs/aileron-pos-rad </property> </product>
          </sum>
        </product>
      </function>
    </axis>

    <axis name="ROLL">
      <!-- C_lb = -0.0849, C_lp = -0.4042, C_lr = 0.0555, C_lda = 0.1202 [G18] -->
      <function name="aero/moment/roll">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <sum>
            <product> <value> -0.084896286 </value> <property> aero/beta-rad </property> </product>
            <product>
              <value> -0.404198 </value>
              <property> aero/bi2vel </property>
              <property> velocities/p-aero-rad_sec </property>
            </product>
            <product>
              <value> 0.0555206 </value>
              <property> aero/bi2vel </property>
              <property> velocities/r-aero-rad_sec </property>
            </product>
            <product> <value> 0.120188141 </value> <property> fcs/aileron-pos-rad </property> </product>
          </sum>
        </product>
      </function>
    </axis>

    <axis name="PITCH">
      <!-- C_m0 = 0.02275, C_ma = -0.4629, C_mq = -1.3012, C_mde = -0.2292 [G18] -->
      <function name="aero/moment/pitch">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/cbarw-ft </property>
          <sum>
            <value> 0.02275 </value>
            <product> <value> -0.4629 </value> <property> aero/alpha-rad </property> </product>
            <product>
              <value> -1.301237037 </value>
              <property> aero/ci2vel </property>
              <property> velocities/q-aero-rad_sec </property>
            </product>
            <product> <value> -0.2292 </value> <property> fcs/elevator-pos-rad </property> </product>
          </sum>
        </product>
      </function>
    </axis>

    <axis name="YAW">
      <!-- C_nb = 0.0283, C_np = 0.00437, C_nr = -0.072, C_nda = -0.00339 [G18] -->
      <function name="aero/moment/yaw">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <sum>
            <product> <value> 0.0283 </value> <property> aero/beta-rad </property> </product>
            <product>
              <value> 0.004365512 </value>
              <property> aero/bi2vel </property>
              <property> velocities/p-aero-rad_sec </property>
            </product>
            <product>
              <value> -0.072 </value>
              <property> aero/bi2vel </property>
              <property> velocities/r-aero-rad_sec </property>
            </product>
            <product> <value> -0.00339 </value> <property> fcs/aileron-pos-rad </property> </product>
          </sum>
        </product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>
