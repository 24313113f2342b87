# What the driver sees: speed, engine speed, gear, pedals and fuel economy.
#
# Fuel economy is given both in litres per 100 km and in miles per US gallon
# (mpg here always means US mpg: 1 US gal = 3.785411784 L, 1 mi = 1609.344 m).
# Instantaneous values are computed from the current fuel rate and speed; when the vehicle
# is (nearly) stationary the distance-based figures are not defined and are published as NaN.

std_msgs/Header header     # stamp = sim-clock time of this reading [s, ns]; frame_id unused
uint64 step                # sim step index [1]

float64 speed_m_s          # vehicle speed [m/s]
float64 speed_km_h         # vehicle speed [km/h]
float64 engine_speed_rpm   # engine speed [rev/min]
int8 gear                  # gear index in force, 0 = neutral, 1..N forward [1]
float64 throttle           # throttle pedal position applied, 0..1 [1]
float64 brake              # brake pedal position applied, 0..1 [1]
float64 clutch             # clutch pedal position γ applied, 0 = down, 1 = up [1]
float64 fuel_rate_l_h      # instantaneous fuel volume flow [L/h]
float64 instant_l_100km    # instantaneous fuel consumption [L/100 km]
float64 instant_mpg        # instantaneous fuel economy [mi/US gal]
float64 average_l_100km    # average consumption since the last reset [L/100 km]
float64 average_mpg        # average fuel economy since the last reset [mi/US gal]
float64 fuel_used_l        # fuel volume used since the last reset [L]
float64 distance_m         # distance travelled since the last reset [m]
float64 elapsed_s          # sim time elapsed since the last reset [s]
uint8 engine_state         # as EngineState: 0 stalled, 1 running, 2 stop-start off, 3 cranking [1]
bool fuel_cut_active       # overrun fuel cut-off active (no fuel while coasting in gear) [bool]
int8 recommended_gear      # gear-shift indicator: the gear of least fuel for the power given now [1]
bool idle_control_active   # the idle controller opens the throttle beyond the pedal (as EngineState) [bool]
float64 accessory_torque_nm # torque the accessories take from the crankshaft (as EngineState) [N·m]
# Free run with an external driver: no demand from it for input_timeout_s of sim time gives zero
# throttle and the configured brake until it sends again (always false / 0 otherwise).
bool input_timeout_active  # the input timeout's brake holds the car [bool]
uint32 input_timeouts      # input timeouts since the start or the last reset [1]
