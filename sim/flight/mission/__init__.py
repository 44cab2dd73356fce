"""Mission mode: a MAVLink mission flown as ArduPlane's AUTO mode flies it (`sim.flight.mission`).

`params` holds ArduPlane's parameter names and defaults; `ap_l1` the AP_L1_Control waypoint and
loiter law; `camera` AP_Camera's distance trigger; `executor` AP_Mission's command sequencing
and ArduPlane's waypoint completion; `autopilot` composes them with TECS and the inner loops.
"""
