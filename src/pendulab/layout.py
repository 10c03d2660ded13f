"""Index layout of every packed array shared by Python, the compiled kernels and the C emitter.

The compiled engine takes a handful of flat ``float64`` / ``int64`` arrays instead of objects;
this module names every slot once, and every reader -- the controller objects
(:mod:`pendulab.controllers`), the filters (:mod:`pendulab.estimation`), the simulator
(:mod:`pendulab.sim`), the live loop and the code generator (:mod:`pendulab.codegen`) -- imports
these names instead of writing offsets.  Numba reads these module-level integers as constants.

Variable-length blocks (gains of an n-state feedback, RST polynomials) come after the fixed
slots of their block; their start is a named offset (``SF_K``) and their length is stored in
the block itself (``SF_N``).
"""

# --- cfg: float64 vector of run settings -------------------------------------------------
TS = 0  # control period, s
NSUB = 1  # RK4 sub-steps per control period
T_FINAL = 2  # duration, s
LOG_EVERY = 3  # log one sample every LOG_EVERY control periods
DELAY = 4  # 1.0: one-sample computation delay
ANGLE_IDX = 5  # state index of the angle that "falls" (metrics)
ANGLE_LIMIT = 6  # |wrapped angle| above this ends the run (rad); <= 0 disables
ANGLE_REF = 7  # reference of that angle for IAE/ISE (rad, wrapped)
SEED = 8  # noise seed
U_MAX = 9  # actuator saturation (symmetric), <= 0: none
DZ_PLANT = 10  # actuator dead band: |u| < DZ_PLANT gives 0
DZ_COMP = 11  # compensating map: command 0<|u| maps to DZ_COMP + |u|(U_MAX-DZ_COMP)/U_MAX
PWM_BITS = 12  # PWM resolution (0: continuous)
V_DROP = 13  # H-bridge drop, subtracted from |u|
I_LIMIT = 14  # current limit (A), <= 0: none
I_R = 15  # armature resistance for the current limit
I_KE = 16  # back-EMF gain (V per unit of the speed state)
I_SPEED_IDX = 17  # state index of the motor speed (relative speed for wheels)
I_SPEED_IDX2 = 18  # optional second index subtracted (phi_dot - theta_dot); -1: none
IMU_ON = 19
IMU_THETA = 20  # state index of the body angle
IMU_THETADOT = 21
IMU_BASEVEL = 22  # state index of the base velocity (x_dot or phi_dot)
IMU_BASESCALE = 23  # base velocity = scale * state (wheel radius for phi_dot)
IMU_D = 24  # IMU distance from the pivot along the body, m
IMU_ACC_STD = 25  # accelerometer noise, m/s² (each axis)
IMU_GYRO_STD = 26  # gyro noise, rad/s
IMU_GYRO_BIAS = 27  # gyro bias, rad/s
IMU_ALPHA = 28  # complementary filter coefficient alpha = T/(T + dt)
IMU_G = 29  # gravity used by the IMU model
IMU_BIAS_COMP = 30  # gyro bias the estimator subtracts (calibration)
N_DIST = 31  # number of disturbance rows
U_SIGN_ERR = 32  # unused slot kept for layout stability
DRIFT_IDX = 33  # state index of the base rate watched for a runaway (-1: none)
TAIL_K = 34  # first control step of the run's last quarter (the "at rest" window)
TAIL_MID_K = 35  # first control step of its last eighth (drift: the two eighths compared)
# IMU front-end quirks of a firmware (neutral: 0, 0, 1, -, 0)
IMU_ANGLE_OFFSET = 36  # added to the accelerometer angle, rad (the board's mounting: 002's 93 deg)
IMU_INC_OFFSET = 37  # added to every gyro increment, rad (002 adds its 93 deg inside the integration)
IMU_INC_SCALE = 38  # gyro increment = rate * dt * scale (002: dt in ms: 1000)
IMU_X0 = 39  # estimate before the first sample (002: prevAngle = 0) ...
IMU_HAS_X0 = 40  # ... if 1 (else the first estimate is the accelerometer angle)
DZ_OFFSET = 41  # actuator: a non-zero command gets this added to its magnitude (002's +-200 counts)
DRIFT_TOL = 42  # a base rate above this (its unit), of one sign and not decaying, is a runaway
CFG_SIZE = 48

# --- sensors: int64 per state mode + float64 per state parameters --------------------------
# (the filters' own memory layouts are below: CF_*, LP_*, FD_*)
SENS_IDEAL = 0
SENS_ENCODER = 1  # quantized position + noise
SENS_FD = 2  # velocity by finite difference of another (measured) state + first-order filter
SENS_IMU_ANGLE = 3  # complementary filter of the IMU model
SENS_GYRO = 4  # gyro rate (with bias, noise; bias compensation subtracted)
# sensor float params per state: [quantum, noise_std, fd_source, fd_every, filt_a, offset]
SP_Q = 0
SP_STD = 1
SP_SRC = 2
SP_EVERY = 3
SP_A = 4
SP_OFFSET = 5  # encoder: zero error added to the quantized reading (a zero calibration's error)
SP_SIZE = 6

# --- disturbances: rows of [kind, t0, t1, amplitude, frequency, target, where] -------------
D_PULSE = 0
D_STEP = 1
D_SINE = 2
D_RANDOM = 3
D_KICK = 4  # state jump of `amplitude` on state `target` at t0
D_TARGET = 5  # column: target state (kick, output), -1 for the input
D_WHERE = 6  # column: 0 the plant input (or a kick), 1 added to the measurement of `target`
DIST_COLS = 7

# --- filter memories (one row of the simulator's per-state sensor memory, SST_SIZE wide) ----
SST_SIZE = 4
# complementary filter (estimation.ComplementaryFilter, the IMU sensor)
CF_X = 0  # estimate, rad
CF_STARTED = 3  # 0 until the first sample
# first-order low-pass / exponential smoother (estimation.ExponentialSmoother)
LP_Y = 1  # output
LP_STARTED = 3
# finite-difference velocity + low-pass (estimation.FirstOrderVelocityFilter, the FD sensor)
FD_PREV = 0  # position at the last difference
FD_V = 1  # filtered velocity (same slot as LP_Y: the low-pass is the FD's second stage)
FD_COUNT = 2  # samples since the last difference
FD_STARTED = 3

# --- controller kinds --------------------------------------------------------------------
C_NONE = 0
C_STATE_FEEDBACK = 1
C_PID = 2
C_RST = 3
C_LTI = 4
C_SUPERVISOR = 5

# --- controller parameter blocks (cpar) and memories (cst) ----------------------------------
# state feedback: [n, Ki, int_idx, int_ref, wrap_idx, K[0..n-1], x_ref[0..n-1]]
SF_N = 0
SF_KI = 1  # integral gain (0: none)
SF_INT_IDX = 2  # state whose error is integrated
SF_INT_REF = 3  # its reference
SF_WRAP = 4  # state whose error is wrapped to [-pi, pi) (-1: none)
SF_K = 5  # K[i] at SF_K + i
# x_ref[i] at SF_K + n + i
SFS_Z = 0  # memory: the integral


def sf_size(n: int) -> int:
    """Length of a state-feedback block for n states."""
    return SF_K + 2 * n


# PID on one measured state
PID_KP = 0
PID_KI = 1
PID_KD = 2
PID_TF = 3  # derivative filter time constant, s
PID_IDX = 4  # measured state
PID_SETPOINT = 5
PID_UMIN = 6
PID_UMAX = 7
PID_WRAP = 8  # 1: wrap the error to [-pi, pi)
# firmware options (the seeds' own PIDs); the defaults (1, 1, 1, 0, ...) leave the textbook PID
PID_ESCALE = 9  # the firmware's error unit per rad (180/pi: a PID on degrees)
PID_OSCALE = 10  # applied input per firmware output unit (7.4/255: PWM counts -> volts)
PID_DTSCALE = 11  # the firmware's time unit per second (1000: dt in milliseconds, 002)
PID_ICLAMP = 12  # |integral of e| limited to this, firmware units (002: 255); 0: none
PID_DCLAMP = 13  # |de/dt| limited to this, firmware units (002: 255); 0: none
PID_IBAND = 14  # integrate only while |e| < this, firmware units (004's I_BAND_DEG); 0: always
PID_EDEAD = 15  # output 0 when |e| < EDEAD and |u| < UDEAD (004's dead zone); 0: off
PID_UDEAD = 16  # ... firmware output units
PID_DTQ = 17  # the firmware's clock tick, s (004: dt from millis(): 0.001); 0: dt is exact
PID_BUMPLESS = 18  # 1: the first derivative uses e(0) as e(-1); 0: e(-1) = 0 (a C global's start)
PID_ANTIWINDUP = 19  # 1: conditional integration while saturated; 0: none (the seeds' firmware)
PID_SIZE = 20
PIDS_I = 0  # memory: integral term (Ki-weighted)
PIDS_D = 1  # filtered derivative term
PIDS_EPREV = 2  # previous error
PIDS_STARTED = 3
PIDS_K = 4  # samples since the start (the firmware clock)
PIDS_STAMP = 5  # the firmware's time stamp of the previous sample, s
PIDS_SIZE = 6

# RST: [nr, ns, nt, idx, setpoint, wrap, R[0..nr-1], S[0..ns-1], T[0..nt-1]]
RST_NR = 0
RST_NS = 1
RST_NT = 2
RST_IDX = 3
RST_SETPOINT = 4
RST_WRAP = 5
RST_COEF = 6  # R starts here, then S, then T
# memory: y(k..k-nr+1) at [0, nr), u(k-1..k-ns+1) at [nr, nr+ns-1), r(k..k-nt+1) at [nr+ns, ...)

# LTI: [nc, n, wrap_idx, Ac (nc x nc, row-major), Bc (nc x n), Cc (nc), Dc (n), x_ref (n)]
LTI_NC = 0
LTI_N = 1
LTI_WRAP = 2
LTI_AC = 3
# memory: xc[0..nc-1]

# swing-up supervisor: fixed head, then a state-feedback block at SUP_SF
SUP_THETA = 0  # pendulum angle state
SUP_THETADOT = 1
SUP_ON = 2  # switch to the stabilizer when |wrap(theta)| < on
SUP_OFF = 3  # back to swing-up when |wrap(theta)| > off
SUP_LAW = 4  # 0: sigma-n (001 eq. 24), 1: energy (Astrom-Furuta)
SUP_K = 5
SUP_NPOW = 6
SUP_J = 7
SUP_MGL = 8
SUP_UMAX = 9  # swing-up command limit (0: none)
SUP_BSIGN = 10
SUP_USE_COS = 11
SUP_SF = 13  # the stabilizer's state-feedback block starts here
SUPS_MODE = 0  # memory: MODE_STABILIZE / MODE_SWINGUP
SUPS_SF = 1  # the stabilizer's memory starts here

# --- modes logged -------------------------------------------------------------------------
MODE_STABILIZE = 0
MODE_SWINGUP = 1
MODE_FELL = 2

# --- metrics vector ------------------------------------------------------------------------
M_IAE = 0
M_ISE = 1
M_MAXABS = 2
M_ENERGY = 3  # integral of u_applied² dt
M_SATFRAC = 4
M_FELL_T = 5  # time the angle limit was crossed, -1 if never
M_NONFINITE_T = 6  # time the state became non-finite, -1 if never
M_STEPS = 7  # control steps done
M_FINAL_ABS = 8  # |angle - ref| at the end
M_SETTLE_T = 9  # last time |angle - ref| was above 2 % of its peak so far (settling)
M_UPRIGHT_T = 10  # first time the supervisor switched to the stabilizer (-1: never)
M_DU = 11  # sum of |u(k) - u(k-1)| of the applied input over the run
M_TAIL_N = 12  # samples in the last quarter
M_TAIL_SAT = 13  # saturated samples in the last quarter
M_TAIL_DU = 14  # sum of |u(k) - u(k-1)| over the last quarter
M_DRIFT_A = 15  # sum of the base rate over the second-to-last eighth
M_DRIFT_B = 16  # ... and over the last eighth
M_DRIFT_NA = 17  # samples in each of those windows
M_DRIFT_NB = 18
M_UABS_MAX = 19  # max |applied input|
M_SIZE = 20

# --- noise generator state (one per trial; sim._random) -------------------------------------
# Numba's np.random stream (MT19937 seeded like np.random.seed(int), polar-method normals) kept
# in an explicit float64 vector, so that every trial of a batch carries its own stream.
RNG_MT = 0  # the 624 words of the Mersenne Twister state
RNG_INDEX = 624  # next word
RNG_HAS_GAUSS = 625  # 1: a second normal deviate is cached
RNG_GAUSS = 626  # ... this one
RNG_SIZE = 627

# --- held values of the closed loop, one column per trial (sim.kernels) ----------------------
H_U = 0  # input held by the zero-order hold
H_U_NEXT = 1  # command waiting for the one-sample delay
H_DRAND = 2  # value of the random input disturbance
H_NSAT = 3  # saturated samples so far
H_EPEAK = 4  # peak angle error so far (settling band)
H_SIZE = 5
