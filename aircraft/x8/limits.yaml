# Limits of the skysweep X8 (aircraft/x8/x8.xml) that the planner must respect.
# Every figure is measured from the JSBSim model by tests/sim/flight/test_x8_model.py (which asserts
# each one against this file), flying with simple PI holds, ISA sea level, calm air, 3.364 kg.

# Level-flight cruise (true airspeed). Trimmed: throttle 0.576, elevator 0.038, aileron 0.0076,
# alpha 2.25 deg; with those controls held the model keeps altitude within 1 m for 60 s
# (test_trimmed_level_flight_holds_altitude_for_60_s).
cruise_airspeed_mps: 17.0

# Body pitch in trimmed level cruise (= the trim angle of attack): the camera is body-fixed, so
# the planned camera frames look along the flight-path angle plus this (test_trimmed_level_...).
cruise_pitch_deg: 2.25

# Planning turn radius at cruise. In still air a 40 m circle needs about 39 deg of bank in this
# model turning right and 38.3 turning left (not the 36 deg of V^2/(g tan phi): the flying wing
# turns with 3 to 5 deg of sideslip, whose side force pushes outward; the propeller's gyroscopic
# moment makes the two ways differ a little, test_turns_both_ways_alike). The steady radius at bank_max_deg is measured below
# (measured.turn_radius_at_bank_max_m, test_steady_turn_radius_at_bank_limit).
min_turn_radius_m: 40.0

# Climb flight-path angle the planner may use. Full throttle holds a 38.7 deg climb at a steady
# 17 m/s (sustained, test_sustained_climb_at_full_throttle_exceeds_max_climb); a 30 deg climb
# from cruise gains 40 m in 4.7 s, airspeed rising to 18.8 m/s (test_climb_and_dive_...).
max_climb_deg: 30.0

# Dive flight-path angle. Not sustainable at cruise speed (no air brake; at idle the motor
# brakes the propeller to a stop): a 30 deg dive at idle from 17 m/s reaches 28.1 m/s after
# 40 m of descent (measured.dive_40m_airspeed_mps) and 35.7 m/s after 130 m. Fine for descents
# of one obstacle height (about 40 m); longer descents should be shallower.
max_dive_deg: 30.0

# Radius of the pull-up and push-over arcs the planner rounds every change of flight-path angle
# to (planner.curves.lift.round_profile). 60 m at 17 m/s is a load-factor change of V^2 / (g R) =
# 0.49 g. The model follows a 60 m pull-up from level flight into the 30 deg climb at full
# throttle, peaking at 4.4 deg angle of attack (stall 9.7 deg; test_pull_up_at_min_radius), so it
# could pull tighter; 60 m is what the autopilot follows closely (reports/wind.md): with sharp
# profile corners it overshoots them by 1 to 2 m and enters the clearance volume near obstacles.
# It is also the vertical curvature over terrain the X8 follows within the camera's 2 m band: over
# the steepest profile the planner makes (30 deg dives and climbs, 60 deg changes of flight-path
# angle through a valley and over a crest, each a 60 m arc), the closed loop (sim.flight.autopilot.x8)
# stays within measured.profile_follow_error_m of it; with 40 m arcs it leaves the band, by 2.61 m
# (tests/sim/flight/test_flight_jsbsim.py, test_the_pull_up_radius_is_the_one_the_x8_follows_...).
# The planner rounds every profile to this radius within the climb and dive limits
# (planner.curves.pullup), and a scenario may not ask for less (sim.scenario.limits).
min_pull_up_radius_m: 60.0

# Largest load factor (lift / weight) a planned path may combine from a turn's bank and a pull-up
# (planner.curves.load_factor, eq. 1). Set by the stall margin: at cruise the airspeed stays at
# least 1.2 times the stall speed at that load, 17 >= 1.2 * 10.8 * sqrt(n), so n <= 1.72. The model
# follows a pull-up commanded at this load from level cruise into the 30 deg climb
# (test_pull_up_at_the_load_factor_limit): the angle of attack peaks at measured.pull_up_alpha_deg
# against the 9.7 deg C_L peak; JSBSim's own load factor (forces/load-factor) overshoots the
# command to measured.pull_up_load_factor_peak behind the test's simple hold, where the airspeed is
# still 1.08 times the stall speed at that load: the margin is what absorbs such overshoots. In steady turns JSBSim's load factor equals eq. 1's within
# 1 % (1.229 against 1.236 g on a 40.6 m circle). The 40 m turn with the 60 m pull-up needs
# 1.66 g at most, so the X8's plans keep their 60 m radius; a tighter turn raises the pull-up radius
# (sim.scenario.limits).
load_factor_max: 1.7

# Bank limit for guidance. Load factor 1.56, stall speed in the turn 13.4 m/s (below cruise).
bank_max_deg: 50.0

# Roll rate the planner may ask for: the sharpness of continuous-curvature turns
# (planner.turns: continuous; sigma = g roll_rate / V^3, planner.curves.ccturns). With the
# autopilot's inner roll loop (sim.flight.autopilot.x8) a step from level to 40 deg of bank takes
# 0.55 s to the right and 0.575 s to the left (mean 72.7 and 69.6 deg/s; 89 and 63 before the
# propeller's excess gyroscopic moment was taken out, issue 20); the limit keeps 35 % below the
# slower, and below the guidance's 60 deg/s bank-command rate limit
# (test_roll_rate_from_level_to_40_deg).
roll_rate_max_deg_s: 45.0

# 1 g stall speed: the slowest airspeed at which JSBSim trims level flight on the
# attached-flow branch (alpha <= 9.5 deg, C_L peak at 9.7 deg), found by bisection to 0.05 m/s
# (test_stall_speed_is_the_slowest_level_trim); 10.77 m/s with the trim thrust.
stall_speed_mps: 10.8

# Figures the tests measure and pin (informative, not planner inputs).
measured:
  turn_radius_at_bank_max_m: 28.4   # steady ground radius at 50 deg right bank, 17 m/s (left: 27.1)
  sustained_climb_deg: 38.7         # full throttle, airspeed held at 17 m/s
  dive_40m_airspeed_mps: 28.1       # airspeed after 40 m of descent at 30 deg, idle
  pull_up_alpha_deg: 5.4            # peak alpha, pull-up commanded at load_factor_max
  pull_up_load_factor_peak: 2.11    # JSBSim's load factor in that pull-up (the hold overshoots)
  roll_rate_0_40_deg_s: 69.6        # mean roll rate, level to 40 deg, the slower (left) way
  profile_follow_error_m: 1.89      # largest height error over the steepest profile, 60 m arcs
