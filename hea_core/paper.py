"""The paper's numbers, written once (SI).

Momeni Kelageri, Heikkilä, Poikelispää, Ghabcheloo, Linjama, Vuorinen, *Design, Fabrication and Control of
an Hydraulic Elastomer Actuator* (Tampere University of Technology). Section names are the paper's; a value
the paper does not give is not here (each package states its own assumptions beside them).
"""

from __future__ import annotations

#: standard gravity (m/s^2; CGPM 1901), for payloads and the tube's own weight
G_STANDARD = 9.80665

# --- the tube (Appendix) --------------------------------------------------------------------------------
LENGTH_M = 0.170  #: active length of the tube
R_OUT_M = 0.008  #: outer radius
R_IN_M = 0.005  #: inner radius
CHOSEN_TURNS = 240  #: hoop fiber turns of the design used for control (PDMS)
CHOSEN_MATERIAL = "PDMS"
#: Shore A hardness per elastomer (Table "Hardness of Elastomers", ASTM D 2240-00)
SHORE_A = {"PUR": 85.0, "TPE": 55.0, "NR": 45.0, "PDMS": 37.0}
#: bench steps as printed: "0.5 to 5 KPa in 0.5 KPa steps" (the unit is discussed in actuator_design.report)
BENCH_STEP_PRINTED_KPA = 0.5
BENCH_TOP_PRINTED_KPA = 5.0
LOAD_CELL_CAPACITY_N = 10.0  #: Kyowa LTS-1KA

# --- the digital hydraulic drive (Section II-B) -----------------------------------------------------------
TANK_VOLUME_M3 = 0.5e-3  #: tank 1, 0.5 l
PUMP_Q_MAX_M3_PER_S = 3.6e-3 / 60.0  #: 3.6 l/min maximum flow of the power unit
MOTOR_POWER_W = 36.0  #: 12 V DC motor, maximum power
SUPPLY_MAX_PA = 600e3  #: "maximum system pressure is limited to about 600 kPa by the pressure switch"
ORIFICE_DIAMETER_M = 0.7e-3  #: on/off valve orifice, "around 0.7 mm"

# --- modelling and control (Section III) -------------------------------------------------------------------
C_A_PA_PER_M3 = 3.3e11  #: linear actuator model p_A = C_A V_A
MIN_VALVE_COMMAND_S = 5e-3  #: shortest acceptable opening/closing command
MBC_TOLERANCE_PA = 10e3  #: error tolerance of the model-based pressure controller
CHIRP_MIN_PA = 150e3  #: chirp reference, minimum
CHIRP_MAX_PA = 250e3  #: chirp reference, maximum
CHIRP_F0_HZ = 0.0  #: chirp start frequency
CHIRP_F1_HZ = 1.0  #: chirp end frequency
KV_HP_FACTOR = 1.08  #: "the flow coefficient of the high-pressure valve is increased for about 8 %"
KV_LP_FACTOR = 1.58  #: "... whereas it is 58 % for the low-pressure valve"
SWITCHING_PERIOD_S = 0.1  #: switching position controller's sampling time
MODULATION_RANGE = (0.15, 0.22)  #: "modulate the valve control signals to get only 15-22 % of their capacity"

# --- hardware and vision (Section II-C, II-D) ---------------------------------------------------------------
CAMERA_SIZE_PX = (800, 600)  #: Microsoft LifeCam resolution used
CAN_PERIOD_S = 5e-3  #: "the communication frequency is 5 ms"
CAN_DELAY_S = 4e-3  #: overall delay, 2 ms each way

# --- experiments (Section IV) --------------------------------------------------------------------------------
FINAL_ERRORS_M = (0.30e-3, 0.36e-3)  #: unloaded position errors, desired points 1 and 2 (Table)
LOADED_PAYLOAD_KG = 0.010  #: payload of the loaded scenario
MAX_PAYLOAD_KG = 0.030  #: "capable of moving payloads up to 30 g"
