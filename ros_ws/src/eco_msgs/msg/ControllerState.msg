# Vehicle controller subsystem state (launch clutch, neutral, gear-change blend).

std_msgs/Header header    # stamp = sim-clock time of this state [s, ns]; frame_id unused
uint64 step               # sim step index [1]

float64 throttle_demand   # driver's demanded throttle α_in after clamping to 0..1 [1]
float64 throttle          # augmented throttle α sent to the engine [1]
float64 clutch_pedal      # clutch pedal position γ sent to the clutch, 0 = down, 1 = up [1]
float64 blend             # gear-change blend parameter λ of eq 12, 1 just after a change, 0 = settled [1]
bool launch_active        # true while the launch (moving-off) clutch ramp is in control [bool]
int8 gear                 # gear index i_G in force, 0 = neutral, 1..N forward [1]
