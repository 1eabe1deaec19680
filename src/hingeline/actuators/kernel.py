"""Compiled plant kernel: every actuator of a plant, sub-stepped, in one numba call.

One function, :func:`run`, advances ``n`` actuators (any mix of technologies, selected per
actuator by its ``P_TECH`` parameter) over ``m`` frames of length ``dt`` with ``nsub`` equal
sub-steps ``h = dt/nsub`` each, and writes frame outputs into a preallocated array. The
co-simulation calls it with ``m = 1`` every JSBSim frame; replay and validation call it once
for a whole series. Nothing here allocates (the lanes' buffers are rows of the context, their
constant rows kept from call to call until :func:`lanes_stale`).

Discretisation (per sub-step ``h``; loads and ambient temperature are held over a frame,
a spring load ``k x`` is re-evaluated every sub-step):

* SHA: ``v = K_q(p_L) A / A_p`` with the valve opening ``A = sat(K_p (x_ref − x))`` from
  the sub-step start, ``x ← x + h v`` (forward Euler of a first-order system with
  ``τ = 50 ms ≫ h``; measured position error 0.08 % of the amplitude at ``h = 0.5 ms``
  against ``h = 20 µs``). With a load mass ``m`` on the piston the load pressure
  ``p_L = (F + m (v⁺ − v)/h)/A_p`` is taken implicitly in the new speed ``v⁺`` (a
  quadratic solved in closed form), so the mass cannot make the sub-step unstable.
  The edges' laminar factor ``λ = (1 + r²)^(-1/4)`` enters that quadratic as
  ``λ² = a_m|Δp|/S``, ``S = √((a_m|Δp|)² + (2 p_cr A)²)``, the quadratic multiplied
  through by ``S`` (the same root, two square roots and one division a sub-step).
* EMA/EHA: motor speed by the trapezoidal rule with the proportional part of the speed
  controller and the viscous friction taken implicitly,
  ``J (ω⁺ − ω) = h (K_t i − T_L − B (ω + ω⁺)/2)``, ``i = K_P (b ω_ref − ω⁺) + z``,
  solved in closed form (no iteration); if ``|i| > i_max`` the current is clamped and
  ``ω⁺`` recomputed; if then ``|R i + K_t ω⁺| > U_max`` the voltage is clamped and
  ``ω⁺`` solved again implicitly with ``i = (±U_max − K_t ω⁺)/R``; the integrator ``z``
  is frozen while either limit binds (anti-windup); ``x ← x + h (g (ω + ω⁺)/2 − k_l F)``
  (``k_l``: EHA pump leakage, 0 for the EMA). The EHA load torque is ``T_L/η_m`` in the
  pump's driving quadrant and ``η_m T_L`` when overhauled. ``R`` is the copper resistance
  at the winding temperature of the frame start, ``R_ref (T − T_CU0)/(T_R_REF − T_CU0)``. The implicit speed loop stays stable at any sub-step (its
  double pole at ``1/τ_ω = 300 s⁻¹`` would need ``h ≪ 3 ms`` explicitly), so coarse
  sub-steps lose accuracy gracefully instead of diverging; accuracy is checked against
  sub-steps of 0.1 ms in the tests.
* Energy per sub-step is booked from the same discrete quantities, so the balance closes
  to round-off *by construction*: with ``ω̄ = (ω + ω⁺)/2``,
  ``½J(ω⁺² − ω²) = h ω̄ (K_t i − T_L,eff − B ω̄)`` exactly, ``U i = R i² + K_t i ω̄``,
  ``P_in = max(U i, 0)/η_REU`` and ``P_loss = P_in − F v̄ − ΔE_kin/h`` with
  ``v̄ = g ω̄ − k_l F`` (copper + friction + pump torque loss and leakage + converter +
  dumped regeneration).
* Temperatures: once per frame, exact exponential of the lumped first-order model with the
  frame-average heat (``τ_th`` ≥ minutes ≫ ``dt``). A winding whose copper loss grows
  faster with temperature than the bay conductance (no equilibrium) books the frame in
  the ``S_RUN`` state (thermal runaway, :attr:`Plant.runaway_s`).

Outputs per frame: position and kinetic energy at the frame end; speed, force, powers and
flow as frame averages (``v = Δx/dt``, ``P = E/dt``) so that ``Σ P dt`` is the exact energy.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import math

import numpy as np
from numba import njit, types
from numba.extending import overload

# technology codes
SHA, EMA, EHA = 0, 1, 2

# parameter columns (common)
P_TECH = 0
P_TH_C = 1  # thermal capacity [J/K]
P_TH_G = 2  # thermal conductance to the bay [W/K]
P_FLOW_HC = 3  # SHA: oil volumetric heat capacity rho*c_p [J/(m3 K)] (0 for EMA/EHA)
P_T_SUP = 4  # SHA: supply-oil temperature [K]
# SHA
P_AP = 5  # piston area [m2]
P_KP = 6  # valve gain [m2/m]
P_AMAX = 7  # valve opening saturation [m2]
P_DPST = 8  # p_s - p_t [Pa]
P_PS = 9  # supply pressure [Pa]
P_CQR = 10  # C_q / sqrt(rho) [m^1.5/kg^0.5]
P_QL0 = 11  # leakage at centre [m3/s]
P_ALK = 12  # opening at which the closing lands' leakage vanishes [m2]
P_NU_A = 13  # oil viscosity, Walther (ASTM D341): log10 log10(nu_cSt + 0.7) = A - B log10 T
P_NU_B = 14
P_LK_NU = 15  # leakage at centre per unit pressure drop and fluidity q_l0 nu_ref/dp_ref [m3/s m2/s /Pa]
P_KCR = 16  # laminar-transition pressure coefficient rho pi Re_cr^2 / (8 C_q^2) [kg/m3]
# SHA supply (one central supply for all the SHA of a plant; read from the first SHA column)
P_QPUMP = 17  # pump flow at full stroke [m3/s]; 0: unlimited (constant p_s)
P_GPUMP = 18  # compensator slope q_pump/dp_band [m3/(s Pa)]
P_CLINE = 19  # compliance of the pressure lines V/beta [m3/Pa]
P_ACC_K = 22  # accumulator gas: V0 p0^(1/n) [m3 Pa^(1/n)] (0: none)
P_ACC_P0 = 23  # accumulator pre-charge pressure [Pa]
# EMA / EHA (share columns 5.. with SHA, selected by P_TECH)
P_G = 5  # transmission x = g theta [m/rad]
P_J = 6  # total rotating inertia on the motor shaft [kg m2]
P_KT = 7  # torque constant [N m/A_rms]
P_R = 8  # three-phase copper resistance 3 R_phase at T_R_REF_K [ohm] (loss R i^2, i in A_rms)
P_IMAX = 9  # current limit [A]
P_B0 = 10  # viscous friction at 20 C [N m s/rad]
P_FRIC_C = 11  # 1: B follows the grease drag law (EMA screw), 0: constant B (EHA motor)
P_KPW = 12  # speed-loop proportional gain [A s/rad]
P_KIW = 13  # speed-loop integral gain [A/rad]
P_BW = 14  # set-point weight of the proportional part
P_KX = 15  # position-loop gain [1/s]
P_WMAX = 16  # speed-reference saturation [rad/s]
P_ETA_REU = 17  # converter efficiency
P_ETA_P = 18  # mechanical (torque) efficiency: EHA pump eta_m, EMA ball screw eta_s
P_RATE = 19  # command rate limit [m/s]
# derived (filled by derive())
P_IAP = 20  # SHA 1/A_p
P_IALK = 21  # SHA 1/A_lk
P_KXG = 20  # drive K_x/g
P_CA = 21  # drive (1/eta + eta)/2: load torque factor at rest
# (P_CB below: (1/eta - eta)/2, the load-proportional Coulomb friction)
P_IETA_REU = 22  # drive 1/eta_REU
P_IJ = 23  # drive 1/J
# travel limits (mechanical end stops) [m]; +-inf: none
P_XMIN = 24
P_XMAX = 25
# load (control-surface) mass reflected to the rod, J/r^2 [kg]: the SHA's piston mass;
# EMA/EHA carry it in P_J as m g^2 (0 here)
P_MASS = 26
# drives: pump leakage and voltage limit
P_KLEAK = 27  # EHA leakage speed per load force C_l/A_p^2 [m/(s N)] (0 for EMA)
P_UMAX = 28  # voltage limit in the kernel's units, 3 V_phase,rms = sqrt(3/2) m U_DC [V]
P_CB = 29  # derived: (1/eta - eta)/2
P_WS = 30  # derived: Coulomb regularisation band [rad/s] = STICTION_BAND * w_max
# EHA oil node (0 capacity: none) and the limits that pick temperature_K
P_OIL_C = 31  # oil node heat capacity [J/K]
P_OIL_G = 32  # oil node conductance to the bay [W/K]
P_LIM_W = 33  # winding limit [K]
P_LIM_O = 34  # oil limit [K]
# SHA redundancy: tandem chambers, their bypass, and the second hydraulic system (its
# supply in the same columns of the first SHA as system 1's: P_QPUMP.. for system 1)
P_NCH = 35  # chambers: 1 simplex (on system 1), 2 tandem (chamber k fed by system k)
P_CDAMP = 36  # bypass damping of one chamber, F = c v through its damping orifice [N s/m]
P_CH1 = 37  # chamber 1 healthy (1) or failed (0: bypass, Plant.lose_channel)
P_CH2 = 38  # chamber 2 healthy (1) or failed (0)
P_QPUMP2 = 39  # system 2: pump flow at full stroke [m3/s]
P_GPUMP2 = 40  # system 2: compensator slope [m3/(s Pa)]
P_CLINE2 = 41  # system 2: line compliance [m3/Pa] (0: unlimited pump, constant p_s)
P_ACC_K2 = 42  # system 2: accumulator gas V0 p0^(1/n)
P_ACC_P02 = 43  # system 2: accumulator pre-charge [Pa]
#: Supply columns of system 1 and 2 (pump flow, compensator slope, lines, accumulator).
SUPPLY_COLUMNS = ((P_QPUMP, P_GPUMP, P_CLINE, P_ACC_K, P_ACC_P0), (P_QPUMP2, P_GPUMP2, P_CLINE2, P_ACC_K2, P_ACC_P02))
# dual-channel drives (P_NCH = 2 there too; see _dual_sub): two motors (EMA) or motor-pump
# channels (EHA) on one equivalent shaft, each with its own REU, speed loop and winding node
P_EPS = 44  # half the position-sensor mismatch [m]: channel 1 reads x - eps, channel 2 x + eps
P_KEQ = 45  # cross-channel current equalisation gain k_eq (fight current / (1 + 2 k_eq))
P_UMAX2 = 46  # channel 2 voltage limit (bus 2) [V], as P_UMAX
P_JCH = 47  # rotor inertia one channel takes away when isolated (EHA motor + pump; 0 EMA) [kg m2]
P_BDAMP = 48  # bypass damping of a non-driving EHA channel's chamber on the shaft c_d g^2 [N m s/rad]
P_STBY = 49  # 1: active-standby (channel 2 starts in its damping mode), 0: active-active
NP = 50

# scratch rows
(W_X, W_W, W_Z, W_XR, W_XC, W_FE, W_EIN, W_EOUT, W_EHEAT, W_FSUM, W_C1, W_C2, W_C3, W_TA, W_DEC,
 W_H, W_DT, W_RT, W_C4, W_EMECH, W_DECO) = range(21)
# SHA per-frame constants of its chamber configuration (see _sha_config) and flow sums
(W_SIA, W_SKA, W_SW1, W_SF1, W_SL1, W_SL2, W_SBM, W_SB, W_SQ1) = range(21, 30)
# (column 0) the sub-step those constants were computed for (0: recompute; a Plant failure
# call clears it) and whether every chamber is active (1)
W_SCF, W_SPL = 30, 31
# dual-channel drives: channel 2's energy and i^2 sums, fight-torque sum, R(T) of winding 2,
# effective shaft inertia and leakage of the frame (they depend on the channels driving)
W_EIN2, W_EHEAT2, W_FF, W_RT2, W_JE, W_KL = range(32, 38)
# (column 0) the sub-step the lanes' constant rows in the context were built for, drive
# groups and SHA lanes (0: rebuild at the next call; see run() and lanes_stale())
W_LCD, W_LCS = 38, 39
NW = 40

# state columns (S_RUN: time [s] a winding spent without a thermal equilibrium, see run())
# S_T: the winding (EMA/EHA) or the oil (SHA); S_TOIL: the EHA oil node
S_X, S_W, S_Z, S_XR, S_T, S_RUN, S_TOIL = 0, 1, 2, 3, 4, 5, 6
S_PS = S_Z  # SHA: system 1 supply pressure [Pa] (the SHA has no speed-loop integrator)
# hydraulic systems (kept in every SHA column; column 0 is read): system 2 pressure, mode
# valves of each system (1: chambers active, 0: bypass) and, cumulative since reset [J],
# the pump's hydraulic work (p - p_t) q_pump and the energy delivered to the actuators
S_PS2, S_MD1, S_MD2, S_EP1, S_EP2, S_ED1, S_ED2 = 7, 8, 9, 10, 11, 12, 13
# dual-channel drives: winding 2; channel k drives (1) or is in its damping mode (0); an
# active-standby take-over pending (channel S_SWC after S_SWT seconds); kinetic energy the
# shaft lost at a channel change (booked as a loss of the next frame)
S_T2, S_A1, S_A2, S_SWT, S_SWC, S_KADJ = 14, 15, 16, 17, 18, 19
NS = 20
#: polytropic exponent of the accumulator gas (nitrogen, fast discharge: adiabatic)
ACC_N = 1.4
#: Mode valves: a chamber goes to bypass when its system's pressure rise p - p_t falls
#: below MODE_OFF_PA and back to active above MODE_ON_PA (hysteresis: no chatter while a
#: lost system decays). 200 / 400 psi, the values FlyByWire's A32NX servo model uses to
#: leave / re-enter position control (linear_actuator.rs); a spring-offset mode valve held
#: by its own system pressure drops out at a small fraction of the 3000 psi rating.
MODE_OFF_PA = 200.0 * 6894.757
MODE_ON_PA = 400.0 * 6894.757
LN10 = math.log(10.0)

# context rows
R_STATE = NP
R_WORK = R_STATE + NS
R_ORDER = R_WORK + NW
R_SPRING = R_ORDER + 1
NCTX = R_SPRING + 1

# output rows
FIELDS = (
    "x_m",
    "v_m_s",
    "force_N",
    "power_in_W",
    "power_out_W",
    "power_loss_W",
    "temp_K",
    "flow_m3_s",
    "dc_power_W",
    "kinetic_J",
    "winding_K",
    "oil_K",
    "flow1_m3_s",
    "flow2_m3_s",
    "pressure1_Pa",
    "pressure2_Pa",
    "pump1_power_W",
    "pump2_power_W",
    "ch1_power_W",
    "ch2_power_W",
    "ch1_winding_K",
    "ch2_winding_K",
    "fight_N",
)
O_X, O_V, O_F, O_PIN, O_POUT, O_PLOSS, O_T, O_Q, O_DC, O_KIN, O_TW, O_TO = range(12)
# SHA: flow drawn from system 1 and 2 (frame averages, O_Q their sum) and the systems'
# pressures at the frame end (NaN for a drive; pressure2 NaN for a simplex)
O_Q1, O_Q2, O_P1, O_P2 = 12, 13, 14, 15
# SHA: hydraulic power of the pump of system 1, 2, (p − p_t) q_pump, frame averages (the same
# in every SHA column; NaN for a drive)
O_PP1, O_PP2 = 16, 17
# dual-channel drives (NaN for the others): DC power and winding of each channel, and the
# fight force K_t (i_1 - i_2)/(2 g) the channels exert against each other (frame average)
O_CP1, O_CP2, O_TW1, O_TW2, O_FF = range(18, 23)
NO = len(FIELDS)

T_REF_K = 293.15
#: Copper resistance law R(T) = R_ref (T - T_CU0_K)/(T_R_REF_K - T_CU0_K): the inferred
#: zero-resistance temperature of annealed copper, -234.5 C (IEC 60287-1 / IEEE Std 119,
#: alpha_20 = 0.00393 1/K), and the catalogue's resistance reference temperature, 25 C.
T_CU0_K = 273.15 - 234.5
T_R_REF_K = 298.15
#: Coulomb friction is regularised over |w| < STICTION_BAND w_max (linear through zero,
#: taken implicitly): a held load gives a definite, sub-step independent current.
STICTION_BAND = 0.01
#: Grease base oil viscosity, Walther (ASTM D341) log10 log10(nu + 0.7) = A - B log10 T,
#: through a PAO 4 base oil (MIL-PRF-81322-class aircraft greases): 16.8 mm2/s at 40 C,
#: 3.9 mm2/s at 100 C (typical PAO 4 data). The ball screw's drag torque follows
#: Palmgren's viscous bearing moment, M_0 proportional to (nu n)^(2/3).
GREASE_NU40_MM2_S = 16.8
GREASE_NU100_MM2_S = 3.9
GREASE_WALTHER_B = ((math.log10(math.log10(GREASE_NU40_MM2_S + 0.7))
                     - math.log10(math.log10(GREASE_NU100_MM2_S + 0.7)))
                    / (math.log10(373.15) - math.log10(313.15)))
GREASE_WALTHER_A = (math.log10(math.log10(GREASE_NU40_MM2_S + 0.7))
                    + GREASE_WALTHER_B * math.log10(313.15))
DRAG_EXPONENT = 2.0 / 3.0


def _libm(name: str):
    """The C library's ``name`` (float64 → float64) called directly from compiled code, or
    ``None``. numba's ``math.exp``/``math.log`` reach glibc's ``__ieee754_exp``/``_log``
    through numba's helper and glibc's error-checking wrapper (``errno``, SVID), about 20
    instructions a call of some 50, and the SHA call them 4 times an actuator a frame.
    glibc's ``__exp_finite``/``__log_finite`` (GLIBC_2.15) are the same functions without the
    wrapper (so the same bits; checked on 4e7 arguments in tests/actuators); elsewhere the
    library's ``exp``/``log``."""
    try:
        import llvmlite.binding as llvm

        lib = ctypes.CDLL(ctypes.util.find_library("m") or "libm.so.6")
        addr = None
        try:
            dlvsym = ctypes.CDLL(None).dlvsym
            dlvsym.restype = ctypes.c_void_p
            dlvsym.argtypes = (ctypes.c_void_p, ctypes.c_char_p, ctypes.c_char_p)
            addr = dlvsym(lib._handle, f"__{name}_finite".encode(), b"GLIBC_2.15")
        except AttributeError:
            pass
        addr = addr or ctypes.cast(getattr(lib, name), ctypes.c_void_p).value
    except (OSError, AttributeError):
        return None
    if not addr:
        return None
    sym = f"hingeline_libm_{name}"
    llvm.add_symbol(sym, addr)
    return types.ExternalFunction(sym, types.float64(types.float64))


#: exp and log for the per-frame SHA terms (viscosity, thermal decay); math's elsewhere
_exp = _libm("exp") or math.exp
_log = _libm("log") or math.log


@njit(cache=True)
def grease_viscosity_mm2_s(t_K):
    """Walther law of the grease base oil [mm²/s] at ``t_K`` [K] (see module constants)."""
    return 10.0 ** (10.0 ** (GREASE_WALTHER_A - GREASE_WALTHER_B * math.log10(t_K))) - 0.7


@njit(cache=True)
def drag_factor(t_K):
    """Screw drag at ``t_K`` over its value at 20 °C: ``(ν(T)/ν(20 °C))^(2/3)``."""
    return (grease_viscosity_mm2_s(t_K) / grease_viscosity_mm2_s(T_REF_K)) ** DRAG_EXPONENT

# status codes returned by run()
OK, BAD_XCMD, BAD_LOAD, BAD_TAMB = 0, 1, 2, 3
SHAPE = -1


@njit(inline="always")
def _clip(v, lim):
    # branch-free saturation to [-lim, lim] (compiles to min/max instructions)
    v = v if v < lim else lim
    return v if v > -lim else -lim


@njit(inline="always")
def _supply_sub(p, pt, qd, dqd, h, c_line, acc_k, acc_p0, qmax, g, pn):
    """Pressure of one hydraulic system after one sub-step, and its pump's flow:
    ``C(p) dp/dt = q_pump(p) − q_d(p)``.

    ``q_pump = min(q_max, g (p_nom − p))`` (pressure compensator: full stroke below
    ``p_nom − q_max/g``, zero flow at ``p_nom``; ``q_max = g = 0``: the pump is lost);
    ``C = V/β + C_acc(p)`` with the gas of the accumulator ``C_acc = V0 p0^(1/n) /
    (n p^(1+1/n))`` above its pre-charge; linearly implicit in the pump slope and in the
    demand slope ``dqd = ∂q_d/∂p`` (stable at any sub-step when the accumulator is empty
    and only the lines' small compliance is left). Returns ``(p⁺, q_pump(p⁺))``."""
    c = c_line
    if p > acc_p0 and acc_k > 0.0:
        c += acc_k / (ACC_N * p ** (1.0 + 1.0 / ACC_N))
    # compensating (pump flow g (p_nom − p) between 0 and q_max)
    p1 = (c * p + h * (g * pn - qd + dqd * p)) / (c + h * (g + dqd))
    qp = g * (pn - p1)
    if qp > qmax:
        # full stroke: the pump gives q_max, the accumulator the rest
        p1 = p + h * (qmax - qd) / (c + h * dqd)
        qp = qmax
    if p1 < pt:
        p1 = pt
    return p1, qp


@njit(inline="always")
def _sha_config(params, work, state, j, h):
    """Per-frame constants of SHA ``j`` from its chambers and the systems' mode valves.

    A chamber is active when it is healthy (``P_CH1``/``P_CH2``) and its system's mode
    valve is open (``S_MD1``/``S_MD2``); otherwise its ports are joined through the bypass
    damping orifice (``F = c v``). Written to the work rows: ``1/A`` of the active area
    (``W_SIA``; the whole piston with both chambers of a tandem or a simplex, half with
    one tandem chamber, 0 with none), the share of the valve opening that meters into it
    (``W_SKA``: the tandem's valve halves each meter half), the weight of system 1 in the
    pressure drop (``W_SW1``: both chambers at equal speed see the mean of the two), the
    share of the metered flow drawn from system 1 (``W_SF1``), the leakage shares of the
    valve halves on each system (``W_SL1``, ``W_SL2``) and the implicit-speed coefficients
    ``m/(h A)`` and ``(m/h + c)/A`` (``W_SBM``, ``W_SB``; ``W_SB`` = ``m/h + c`` with no
    active chamber)."""
    iap = params[P_IAP, j]
    cd = params[P_CDAMP, j]
    a1 = params[P_CH1, j] != 0.0 and state[S_MD1, 0] != 0.0
    tandem = params[P_NCH, j] == 2.0
    a2 = tandem and params[P_CH2, j] != 0.0 and state[S_MD2, 0] != 0.0
    # each valve half of a tandem leaks half the simplex valve's leakage (half its ports)
    sl1, sl2 = (0.5, 0.5) if tandem else (1.0, 0.0)
    ia, ka, w1, f1, c = iap, 1.0, 1.0, 1.0, 0.0
    if a1 and a2:
        w1, f1 = 0.5, 0.5
    elif a1 and tandem:  # on chamber 1 alone: half the area, chamber 2 in bypass
        ia, ka, c = 2.0 * iap, 0.5, cd
    elif a2:
        ia, ka, w1, f1, c = 2.0 * iap, 0.5, 0.0, 0.0, cd
    elif not a1:  # no chamber active: the rod is free, damped by every bypass
        ia, ka, c = 0.0, 0.0, (2.0 * cd if tandem else cd)
    mass = params[P_MASS, j]
    work[W_SIA, j] = ia
    work[W_SKA, j] = ka
    work[W_SW1, j] = w1
    work[W_SF1, j] = f1
    work[W_SL1, j] = sl1
    work[W_SL2, j] = sl2
    if ia > 0.0:
        bm = mass * ia / h
        work[W_SBM, j] = bm
        work[W_SB, j] = bm + c * ia
    else:
        work[W_SBM, j] = 0.0
        work[W_SB, j] = mass / h + c


@njit(inline="always")
def _oil_viscosity_m2_s(params, j, t_K):
    """Kinematic viscosity of SHA ``j``'s oil at ``t_K`` (Walther, ASTM D341:
    ``log10 log10(ν_cSt + 0.7) = A − B log10 T``). As exp(ln 10 (A − B log10 T)) =
    exp(ln 10 A − B ln T) and 10^y = exp(ln 10 y): one log and two exp, 18 ns a SHA against
    31 ns for log10 and two pow (ν within 7e-14, the round-off of the double exponential)."""
    return (_exp(LN10 * _exp(LN10 * params[P_NU_A, j] - params[P_NU_B, j] * _log(t_K))) - 0.7) * 1e-6


@njit(inline="always")
def _sha_configure(params, work, state, n_sha, h):
    """:func:`_sha_config` of every SHA, and whether every chamber is active (``W_SPL``)."""
    pl = 1.0
    for j in range(n_sha):
        _sha_config(params, work, state, j, h)
        if work[W_SKA, j] != 1.0 or work[W_SF1, j] != work[W_SL1, j]:
            pl = 0.0
    work[W_SCF, 0] = h
    work[W_SPL, 0] = pl


# -- SHA lanes: every SHA of a plant advanced together, one lane each ----------------------
# With unlimited pumps, all chambers active and a mass (or bypass damping) on every piston,
# the SHA sub-step is the same branch-free arithmetic for every actuator: written as a loop
# over L lanes of a scratch buffer (row q of lane i at q*L + i, a layout the compiler
# can see does not alias) it is vectorised, 4 SHA per AVX register, the branches as selects.
# IEEE square roots and divisions are exact in every lane, so each lane computes what the
# per-sub-step loop of run() computes (bit-identical); the sub-step is then bound by the
# latency of one chain (two square roots and a division), not by the instruction count of
# seven SHA (in scalar groups with their state in registers they were no faster than that loop).
# Lane rows (L lanes, the drive lanes' width): state and sums, frame inputs and viscosity
# terms (per frame), constants (filled when the chamber configuration or the sub-step changes).
(Q_X, Q_W, Q_EIN, Q_EHEAT, Q_EOUT, Q_FSUM, Q_XC, Q_FE, Q_C2T, Q_CR2, Q_C1DP, Q_KS, Q_KP, Q_AMAX,
 Q_IAP, Q_DPST, Q_B, Q_SBM, Q_CQR, Q_AP, Q_IALK, Q_X0, Q_W0, Q_T,
 # _sha_frames: the frame end's constants, its inputs and intermediate values
 Q_XMIN, Q_XMAX, Q_THG, Q_MASS, Q_FHC, Q_TSUP, Q_THC, Q_SF1, Q_TA, Q_NU, Q_V, Q_FAVG, Q_EI, Q_EO,
 Q_QAVG, Q_KIN, Q_DKIN, Q_TEQ, Q_ARG, Q_DEC, Q_Q1, Q_KCR, Q_LKNU) = range(47)
NQ = 47


@njit(inline="always")
def _sha_lane_ok(work, j):
    """Whether SHA ``j`` can be a lane (a chamber active, a mass or damping on the piston:
    the branch of run()'s SHA sub-step the lanes compute)."""
    return work[W_SIA, j] != 0.0 and work[W_SB, j] != 0.0


@njit(cache=True)
def _sha_lanes_consts(params, work, k_spring, j0, cnt, dpst, lb):
    """The constant rows of the lanes of SHA ``j0 .. j0 + cnt - 1`` (unused lanes repeat the
    first SHA: finite values, results discarded)."""
    for i in range(L):
        j = j0 + (i if i < cnt else 0)
        lb[Q_KS * L + i] = k_spring[j]
        lb[Q_KP * L + i] = params[P_KP, j]
        lb[Q_AMAX * L + i] = params[P_AMAX, j]
        lb[Q_IAP * L + i] = work[W_SIA, j]
        lb[Q_DPST * L + i] = dpst
        lb[Q_B * L + i] = work[W_SB, j]
        lb[Q_SBM * L + i] = work[W_SBM, j]
        lb[Q_CQR * L + i] = params[P_CQR, j]
        lb[Q_AP * L + i] = params[P_AP, j]  # (the whole piston: every chamber active)
        lb[Q_IALK * L + i] = params[P_IALK, j]
        lb[Q_XMIN * L + i] = params[P_XMIN, j]
        lb[Q_XMAX * L + i] = params[P_XMAX, j]
        lb[Q_THG * L + i] = params[P_TH_G, j]
        lb[Q_MASS * L + i] = params[P_MASS, j]
        lb[Q_FHC * L + i] = params[P_FLOW_HC, j]
        lb[Q_TSUP * L + i] = params[P_T_SUP, j]
        lb[Q_THC * L + i] = params[P_TH_C, j]
        lb[Q_SF1 * L + i] = work[W_SF1, j]
        lb[Q_KCR * L + i] = params[P_KCR, j]
        lb[Q_LKNU * L + i] = params[P_LK_NU, j]


@njit(inline="always")
def _sha_lane_sub(lb, i, h, x, f):
    """One sub-step of lane ``i`` of :func:`_sha_frames` from position ``x`` under force ``f``."""
    # run()'s SHA sub-step, its branch with an active chamber, b != 0 and plain (the
    # metering share is 1, |A| 1 = |A|; the sign as a select: dpst - (-t) = dpst + t)
    a = _clip(lb[Q_KP * L + i] * (lb[Q_XC * L + i] - x), lb[Q_AMAX * L + i])
    iap = lb[Q_IAP * L + i]
    pos = a >= 0.0
    t = f * iap - lb[Q_SBM * L + i] * lb[Q_W * L + i]
    dp = lb[Q_DPST * L + i] - t if pos else lb[Q_DPST * L + i] + t
    adp = abs(dp)
    am = abs(a)
    den = am * adp
    laminar = lb[Q_C2T * L + i] > den and den > 0.0
    kq = am * lb[Q_CQR * L + i] * iap
    k2t = kq * kq
    k2l = k2t * den
    # (both edge regimes evaluated, one selected: no branch in the lanes)
    el = 4.0 * k2l * adp * math.sqrt(den * den + lb[Q_CR2 * L + i])
    k2 = k2l if laminar else k2t
    e = el if laminar else 4.0 * k2t * adp
    b = lb[Q_B * L + i]
    dd = k2 * b + math.sqrt(k2 * k2 * b * b + e)
    v = (2.0 if pos else -2.0) * k2 * dp / dd
    v = v if dd > 0.0 else 0.0
    q = v * lb[Q_AP * L + i]
    qs = abs(q) if dp >= 0.0 else 0.0
    lf = 1.0 - am * lb[Q_IALK * L + i]
    lf = lf if lf > 0.0 else 0.0
    qt = qs + lb[Q_C1DP * L + i] * lf
    lb[Q_EIN * L + i] += lb[Q_DPST * L + i] * qt
    lb[Q_EHEAT * L + i] += qt
    lb[Q_EOUT * L + i] += f * v
    lb[Q_FSUM * L + i] += f
    lb[Q_X * L + i] = x + h * v
    lb[Q_W * L + i] = v


@njit(inline="always")
def _book_pumps(state, out, order, k, n_sha, idt, ep1, ep2, ed1, ed2):
    """Frame ``k``'s pump work ``ep`` and energy delivered ``ed`` of each system [J]: summed
    into the state (column 0) and, as powers, into every SHA's outputs."""
    state[S_EP1, 0] += ep1
    state[S_EP2, 0] += ep2
    state[S_ED1, 0] += ed1
    state[S_ED2, 0] += ed2
    for j in range(n_sha):
        u = int(order[j])
        out[O_PP1, k, u] = ep1 * idt
        out[O_PP2, k, u] = ep2 * idt


@njit(inline="always")
def _sha_lane_steps(lb, h, nsub):
    """The ``nsub`` sub-steps of a frame for the ``L`` lanes of ``lb``."""
    # (a second loop with the force taken as the load where there is no spring, x off the
    # force's path, measured no faster: the chain through the roots and the division binds)
    for _ in range(nsub):
        for i in range(L):
            x = lb[Q_X * L + i]
            _sha_lane_sub(lb, i, h, x, lb[Q_FE * L + i] + lb[Q_KS * L + i] * x)


@njit(cache=True, error_model="numpy", boundscheck=False)
def _sha_frames(params, state, work, order, h, dt, nsub, n_sha, x_cmd, load, t_amb, out, lbuf):
    """Every frame of a :func:`run` call for its SHA when they go as lanes (three or more,
    unlimited pumps, every chamber active: the SHA are then independent of each other and of
    the drives, and their configuration is constant over the call).

    Frame by frame, for ``L`` SHA at a time: the set-up, the oil viscosity, the sub-steps
    (:func:`_sha_lane_steps`) and the frame end (end stops, energies, thermal update,
    outputs, the pumps' work) — run()'s operations for these SHA in the same order, so the
    results are bit-identical to its per-SHA loops, with position, speed and temperature
    kept in the lane rows from frame to frame instead of passing through state and work."""
    m = _frames(x_cmd)
    idt = 1.0 / dt
    isub = 1.0 / nsub
    dnom = params[P_DPST, 0]
    ps = state[S_PS, 0]
    ps2 = state[S_PS2, 0]
    ng = (n_sha + L - 1) // L
    for g in range(ng):
        lb = lbuf[g * NQ * L:(g + 1) * NQ * L]
        for i in range(L):
            j = g * L + (i if g * L + i < n_sha else 0)
            lb[Q_X * L + i] = state[S_X, j]
            lb[Q_W * L + i] = state[S_W, j]
            lb[Q_T * L + i] = state[S_T, j]
    for k in range(m):
        sum1 = 0.0  # flow drawn from each system, summed over the SHA and sub-steps
        sum2 = 0.0
        for g in range(ng):
            j0 = g * L
            cnt = min(L, n_sha - j0)
            lb = lbuf[g * NQ * L:(g + 1) * NQ * L]
            # (lanes past cnt repeat the first SHA: their inputs are lane 0's)
            for i in range(L):
                j = j0 + (i if i < cnt else 0)
                u = int(order[j])
                lb[Q_XC * L + i] = _at(x_cmd, k, u)
                lb[Q_FE * L + i] = _at(load, k, u)
                lb[Q_TA * L + i] = _at(t_amb, k, u)
            for i in range(cnt):
                # oil viscosity at the frame-start temperature (as run(), which says why)
                j = j0 + i
                lb[Q_NU * L + i] = _oil_viscosity_m2_s(params, j, lb[Q_T * L + i])
            for i in range(cnt, L):
                lb[Q_NU * L + i] = lb[Q_NU * L]
            # (the loops over L lanes without calls are vectorised, one SIMD lane each)
            for i in range(L):
                lb[Q_X0 * L + i] = lb[Q_X * L + i]
                lb[Q_W0 * L + i] = lb[Q_W * L + i]
                lb[Q_EIN * L + i] = 0.0
                lb[Q_EHEAT * L + i] = 0.0
                lb[Q_EOUT * L + i] = 0.0
                lb[Q_FSUM * L + i] = 0.0
                nu = lb[Q_NU * L + i]
                c2 = lb[Q_KCR * L + i] * nu * nu
                cr = 2.0 * c2
                lb[Q_C2T * L + i] = 2e4 * c2
                lb[Q_CR2 * L + i] = cr * cr
                lb[Q_C1DP * L + i] = lb[Q_LKNU * L + i] / nu * dnom
            _sha_lane_steps(lb, h, nsub)
            # frame end: end stops, energies, the thermal update's equilibrium and decay
            for i in range(L):
                x = lb[Q_X * L + i]
                x0 = lb[Q_X0 * L + i]
                hi = x > lb[Q_XMAX * L + i]
                lo = x < lb[Q_XMIN * L + i]
                x = lb[Q_XMAX * L + i] if hi else (lb[Q_XMIN * L + i] if lo else x)
                stopped = hi | lo
                v = (x - x0) * idt
                gth = lb[Q_THG * L + i]
                f_avg = lb[Q_FSUM * L + i] * isub
                e_in = h * lb[Q_EIN * L + i]
                e_out = f_avg * (x - x0) if stopped else h * lb[Q_EOUT * L + i]
                q_avg = lb[Q_EHEAT * L + i] * isub
                mass = lb[Q_MASS * L + i]
                w = 0.0 if stopped else lb[Q_W * L + i]
                w = w if mass != 0.0 else v
                kin = 0.5 * mass * w * w
                w0 = lb[Q_W0 * L + i]
                dkin = kin - 0.5 * mass * w0 * w0
                gf = lb[Q_FHC * L + i] * q_avg
                gt = gth + gf
                lb[Q_TEQ * L + i] = ((e_in - e_out - dkin) * idt + gth * lb[Q_TA * L + i]
                                     + gf * lb[Q_TSUP * L + i]) / gt
                lb[Q_ARG * L + i] = -dt * gt / lb[Q_THC * L + i]
                lb[Q_X * L + i] = x
                lb[Q_W * L + i] = w
                lb[Q_V * L + i] = v
                lb[Q_FAVG * L + i] = f_avg
                lb[Q_EI * L + i] = e_in
                lb[Q_EO * L + i] = e_out
                lb[Q_QAVG * L + i] = q_avg
                lb[Q_KIN * L + i] = kin
                lb[Q_DKIN * L + i] = dkin
            for i in range(cnt):
                lb[Q_DEC * L + i] = _exp(lb[Q_ARG * L + i])
            for i in range(cnt, L):
                lb[Q_DEC * L + i] = lb[Q_DEC * L]
            for i in range(L):
                t_eq = lb[Q_TEQ * L + i]
                lb[Q_T * L + i] = t_eq + (lb[Q_T * L + i] - t_eq) * lb[Q_DEC * L + i]
                lb[Q_Q1 * L + i] = lb[Q_SF1 * L + i] * lb[Q_EHEAT * L + i]
            for i in range(cnt):
                j = j0 + i
                u = int(order[j])
                eheat = lb[Q_EHEAT * L + i]
                q1 = lb[Q_Q1 * L + i]
                q2 = eheat - q1  # system 2's share of the flow drawn
                sum1 += q1
                sum2 += q2
                e_in = lb[Q_EI * L + i]
                e_out = lb[Q_EO * L + i]
                t = lb[Q_T * L + i]
                out[O_Q1, k, u] = q1 * isub
                out[O_Q2, k, u] = q2 * isub
                out[O_P1, k, u] = ps
                out[O_P2, k, u] = ps2 if params[P_NCH, j] == 2.0 else math.nan
                out[O_X, k, u] = lb[Q_X * L + i]
                out[O_V, k, u] = lb[Q_V * L + i]
                out[O_F, k, u] = lb[Q_FAVG * L + i]
                out[O_PIN, k, u] = e_in * idt
                out[O_POUT, k, u] = e_out * idt
                out[O_PLOSS, k, u] = (e_in - e_out - lb[Q_DKIN * L + i]) * idt
                out[O_T, k, u] = t
                out[O_Q, k, u] = lb[Q_QAVG * L + i]
                out[O_DC, k, u] = 0.0
                out[O_KIN, k, u] = lb[Q_KIN * L + i]
                out[O_TW, k, u] = math.nan
                out[O_TO, k, u] = t
                out[O_CP1, k, u] = math.nan
                out[O_CP2, k, u] = math.nan
                out[O_TW1, k, u] = math.nan
                out[O_TW2, k, u] = math.nan
                out[O_FF, k, u] = math.nan
            for i in range(cnt, L):
                # the padding lanes follow their first lane (finite values, results dropped)
                lb[Q_X * L + i] = lb[Q_X * L]
                lb[Q_W * L + i] = lb[Q_W * L]
                lb[Q_T * L + i] = lb[Q_T * L]
        # an unlimited pump gives what is drawn at the nominal pressure
        ep1 = h * dnom * sum1
        ep2 = h * dnom * sum2
        _book_pumps(state, out, order, k, n_sha, idt, ep1, ep2, ep1, ep2)
    if m > 0:
        for j in range(n_sha):
            lb = lbuf[(j // L) * NQ * L:(j // L + 1) * NQ * L]
            i = j % L
            state[S_X, j] = lb[Q_X * L + i]
            state[S_W, j] = lb[Q_W * L + i]
            state[S_T, j] = lb[Q_T * L + i]
            state[S_XR, j] = lb[Q_XC * L + i]
            state[S_PS, j] = ps
            state[S_PS2, j] = ps2


@njit(inline="always")
def _drive_consts(params, j, h, xc, fe, ks, c1, c2, c3, r, c4):
    """Per-frame constants of drive ``j`` for :func:`_drive_sub` (h-scaled gains)."""
    hj = h * params[P_IJ, j]
    ka = params[P_KT, j] * hj
    ws = params[P_WS, j]
    return (xc, fe, ks, params[P_RATE, j] * h, params[P_KXG, j], params[P_WMAX, j],
            params[P_G, j], params[P_CA, j], params[P_CB, j], hj, ka,
            params[P_KPW, j], params[P_BW, j], c1, c2, c3, params[P_IMAX, j],
            h * params[P_KIW, j], r, params[P_KT, j], h, params[P_KLEAK, j], params[P_UMAX, j],
            c4, ka / r, 1.0 / r, ws, 0.5 * hj / ws, 1.0 / c2, 1.0 / c3, 1.0 / c4)


@njit(inline="always")
def _load_torque(w, tl, ca, cb, ws, hjws):
    """Load torque ``tl`` through the screw (EMA) or pump (EHA) with a torque efficiency
    η: ``T_L/η`` driving, ``η T_L`` overhauled, i.e. ``c_a T_L`` plus a Coulomb friction
    ``c_b |T_L|`` against the motion. Outside the band ``|ω| < ω_s`` it is explicit (sign
    of ω at the sub-step start); inside it is linear in ω and implicit (an extra viscous
    term ``hb``), so a held load has a definite friction and no sign chatter. (An EHA
    holding a load turns forward at its leakage speed, outside the band, in its driving
    quadrant.) Returns ``(T_L,eff, hb)``."""
    tc = cb * abs(tl)
    if w >= ws:
        return ca * tl + tc, 0.0
    if w <= -ws:
        return ca * tl - tc, 0.0
    return ca * tl, hjws * tc


@njit(inline="always")
def _drive_sub(s, p):
    """One EMA/EHA sub-step (see module doc): state ``s`` → new state; ``p`` = the
    actuator's per-frame constants (:func:`_drive_consts`)."""
    x, w, z, xr, e_in, e_heat, e_out, f_sum, e_mech = s
    (xc, fe, ks, rate, kxg, wmax, g, ca, cb, hj, ka, kpw, bw, c1, c2, c3, imax,
     hki, r, kt, h, kl, umax, c4, kar, ir, ws, hjws, ic2, ic3, ic4) = p
    xr = xr + _clip(xc - xr, rate)
    wr = _clip(kxg * (xr - x), wmax)
    f = fe + ks * x
    tl = f * g
    tle, hb = _load_torque(w, tl, ca, cb, ws, hjws)
    bwr = bw * wr
    c0 = w * (c1 - hb) - hj * tle
    d2 = c2 if hb == 0.0 else 1.0 / (ic2 + hb)
    w1 = (c0 + ka * (kpw * bwr + z)) * d2
    i = kpw * (bwr - w1) + z
    free = True
    if abs(i) > imax:
        i = imax if i > 0.0 else -imax
        w1 = (c0 + ka * i) / (ic3 + hb)
        free = False
    # voltage limit |R i + K_t w+| <= U_max, implicit in w+ (the back-EMF damping
    # K_t^2/R can be stiff): J (w+ - w) = h (K_t (U - K_t w+)/R - T_eff - B w_mean)
    u = r * i + kt * w1
    if abs(u) > umax:
        uv = umax if u > 0.0 else -umax
        w1 = (c0 + kar * uv) / (ic4 + hb)
        i = (uv - kt * w1) * ir
        free = False
    if free:
        z += hki * (wr - w1)  # anti-windup: integrate only while neither limit binds
    wm = 0.5 * (w + w1)
    ui = i * (r * i + kt * wm)
    e_in += ui if ui > 0.0 else 0.0
    e_heat += i * i
    e_mech += kt * i * wm  # shaft power past the air gap
    # rod speed: pump flow less leakage (k_l = 0 for the EMA)
    v = g * wm - kl * f
    e_out += f * v
    f_sum += f
    return x + h * v, w1, z, xr, e_in, e_heat, e_out, f_sum, e_mech


@njit(inline="always")
def _drive_load(params, work, k_spring, h, j):
    """State tuple and per-frame constants of drive ``j``."""
    st = (work[W_X, j], work[W_W, j], work[W_Z, j], work[W_XR, j], 0.0, 0.0, 0.0, 0.0, 0.0)
    p = _drive_consts(params, j, h, work[W_XC, j], work[W_FE, j], k_spring[j], work[W_C1, j],
                      work[W_C2, j], work[W_C3, j], work[W_RT, j], work[W_C4, j])
    return st, p


@njit(inline="always")
def _drive_store(work, j, st):
    work[W_X, j] = st[0]
    work[W_W, j] = st[1]
    work[W_Z, j] = st[2]
    work[W_XR, j] = st[3]
    work[W_EIN, j] = st[4]
    work[W_EHEAT, j] = st[5]
    work[W_EOUT, j] = st[6]
    work[W_FSUM, j] = st[7]
    work[W_EMECH, j] = st[8]



# -- dual-channel drives -----------------------------------------------------------------
# Two channels (motor + REU, or motor-pump + REU) on one equivalent shaft: the EMA's two
# motors sum their torques on the screw; the EHA's two motor-pumps each feed one chamber of
# a tandem piston, kinematically locked to the rod through the (incompressible) oil. Each
# channel closes its position and speed loops on its own position sensor; the integral
# part is common (the channels exchange it over the cross-channel data link) and the
# proportional currents are equalised, i_k += -k_eq (i_k - i_other), so that the fight
# current of a sensor mismatch is divided by 1 + 2 k_eq (docs/actuators.md). A channel not
# driving is in its damping mode: EMA windings open (no current), EHA pump isolated with
# its chamber bypassed through a damping orifice (linear, c_d) and its rotor off the shaft.


@njit(inline="always")
def _dual_ab(a1, a2, f1, f2, p1, p2, al1, be1, al2, be2, kpw, ke, qeq):
    """Channel currents ``i_k = α_k + β_k ω⁺`` (affine in the new shaft speed): a free
    channel ``i_k = p_k − K_P ω⁺`` equalised against the other (when both drive), a
    limited one as given (``al_k, be_k``), one not driving 0."""
    if a1 and a2:
        if f1 and f2:
            m = 0.5 * (p1 + p2)
            d = qeq * 0.5 * (p1 - p2)
            return m + d, -kpw, m - d, -kpw
        ie = 1.0 / (1.0 + ke)
        if f1:
            return (p1 + ke * al2) * ie, (ke * be2 - kpw) * ie, al2, be2
        if f2:
            return al1, be1, (p2 + ke * al1) * ie, (ke * be1 - kpw) * ie
        return al1, be1, al2, be2
    if a1:
        if f1:
            return p1, -kpw, 0.0, 0.0
        return al1, be1, 0.0, 0.0
    if a2:
        if f2:
            return 0.0, 0.0, p2, -kpw
        return 0.0, 0.0, al2, be2
    return 0.0, 0.0, 0.0, 0.0


@njit(inline="always")
def _dual_consts(params, work, state, k_spring, h, j):
    """Per-frame constants of dual drive ``j`` for :func:`_dual_sub`."""
    hj = h / work[W_JE, j]
    ke = params[P_KEQ, j]
    ws = params[P_WS, j]
    kpw = params[P_KPW, j]
    ka = params[P_KT, j] * hj
    ic3 = 1.0 / work[W_C3, j]
    qeq = 1.0 / (1.0 + 2.0 * ke)
    return (work[W_XC, j], work[W_FE, j], k_spring[j], params[P_RATE, j] * h, params[P_KXG, j],
            params[P_WMAX, j], params[P_G, j], params[P_CA, j], params[P_CB, j], hj, ka, kpw,
            params[P_BW, j], work[W_C1, j], ic3, params[P_IMAX, j], h * params[P_KIW, j],
            work[W_RT, j], work[W_RT2, j], params[P_KT, j], work[W_KL, j], params[P_UMAX, j],
            params[P_UMAX2, j], state[S_A1, j] != 0.0, state[S_A2, j] != 0.0, params[P_EPS, j],
            ke, qeq, ws, 0.5 * hj / ws, h, 1.0 / (ic3 + 2.0 * ka * kpw), 0.5 * qeq * kpw * params[P_BW, j])


@njit(inline="always")
def _dual_sub(s, p):
    """One sub-step of a dual-channel drive (see the block comment above): the shaft
    ``J (ω⁺ − ω) = h (K_t (i_1 + i_2) − T_L,eff − B ω̄)`` solved in closed form with each
    channel's current free, current-limited or voltage-limited (checked in that order, as
    :func:`_drive_sub`); state and energies as there, per channel."""
    x, w, z, xr, e1, e2, q1, q2, e_out, f_sum, e_mech, ffs = s
    (xc, fe, ks, rate, kxg, wmax, g, ca, cb, hj, ka, kpw, bw, c1, ic3, imax, hki, r1, r2,
     kt, kl, u1, u2, a1, a2, eps, ke, qeq, ws, hjws, h, dd, kd) = p
    xr = xr + _clip(xc - xr, rate)
    wr1 = _clip(kxg * (xr - x + eps), wmax)  # channel 1 reads x - eps
    wr2 = _clip(kxg * (xr - x - eps), wmax)  # channel 2 reads x + eps
    f = fe + ks * x
    tle, hb = _load_torque(w, f * g, ca, cb, ws, hjws)
    c0 = w * (c1 - hb) - hj * tle
    both = a1 and a2
    if both:
        # both free: common current m - K_P w+, differential d (no w+ in it)
        m = kpw * bw * 0.5 * (wr1 + wr2) + z
        d = kd * (wr1 - wr2)
        w1 = (c0 + 2.0 * ka * m) * (dd if hb == 0.0 else 1.0 / (1.0 / dd + hb))
        ic = m - kpw * w1
        i1 = ic + d
        i2 = ic - d
        f1 = abs(i1) <= imax
        f2 = abs(i2) <= imax
    else:
        i1 = i2 = 0.0
        f1 = f2 = True
    p1 = kpw * bw * wr1 + z
    p2 = kpw * bw * wr2 + z
    den = ic3 + hb
    if not both or not (f1 and f2):
        if not both:
            al1, be1, al2, be2 = _dual_ab(a1, a2, True, True, p1, p2, 0.0, 0.0, 0.0, 0.0, kpw, ke, qeq)
            w1 = (c0 + ka * (al1 + al2)) / (den - ka * (be1 + be2))
            i1 = al1 + be1 * w1
            i2 = al2 + be2 * w1
            f1 = not (a1 and abs(i1) > imax)
            f2 = not (a2 and abs(i2) > imax)
        if not (f1 and f2):
            al1, be1, al2, be2 = _dual_ab(a1, a2, f1, f2, p1, p2, imax if i1 > 0.0 else -imax, 0.0,
                                          imax if i2 > 0.0 else -imax, 0.0, kpw, ke, qeq)
            w1 = (c0 + ka * (al1 + al2)) / (den - ka * (be1 + be2))
            i1 = al1 + be1 * w1
            i2 = al2 + be2 * w1
    free = f1 and f2
    u1v = r1 * i1 + kt * w1
    u2v = r2 * i2 + kt * w1
    v1 = a1 and abs(u1v) > u1
    v2 = a2 and abs(u2v) > u2
    if v1 or v2:
        free = False
        al1 = imax if i1 > 0.0 else -imax
        al2 = imax if i2 > 0.0 else -imax
        be1 = be2 = 0.0
        if v1:
            al1, be1 = (u1 if u1v > 0.0 else -u1) / r1, -kt / r1
        if v2:
            al2, be2 = (u2 if u2v > 0.0 else -u2) / r2, -kt / r2
        # a channel that was free stays free (equalised against the limited one)
        al1, be1, al2, be2 = _dual_ab(a1, a2, f1 and not v1, f2 and not v2, p1, p2, al1, be1,
                                      al2, be2, kpw, ke, qeq)
        w1 = (c0 + ka * (al1 + al2)) / (den - ka * (be1 + be2))
        i1 = al1 + be1 * w1
        i2 = al2 + be2 * w1
    if free and (a1 or a2):
        # common integrator of the driving channels' speed error (anti-windup as one drive)
        wz = 0.5 * (wr1 + wr2) if both else (wr1 if a1 else wr2)
        z += hki * (wz - w1)
    wm = 0.5 * (w + w1)
    ui = i1 * (r1 * i1 + kt * wm)
    e1 += ui if ui > 0.0 else 0.0
    ui = i2 * (r2 * i2 + kt * wm)
    e2 += ui if ui > 0.0 else 0.0
    q1 += i1 * i1
    q2 += i2 * i2
    e_mech += kt * (i1 + i2) * wm
    ffs += kt * (i1 - i2) if both else 0.0
    v = g * wm - kl * f
    e_out += f * v
    f_sum += f
    return x + h * v, w1, z, xr, e1, e2, q1, q2, e_out, f_sum, e_mech, ffs


@njit(inline="always")
def _dual_load(params, work, state, k_spring, h, j):
    st = (work[W_X, j], work[W_W, j], work[W_Z, j], work[W_XR, j], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
          0.0, 0.0)
    return st, _dual_consts(params, work, state, k_spring, h, j)


@njit(inline="always")
def _dual_store(work, j, st):
    work[W_X, j] = st[0]
    work[W_W, j] = st[1]
    work[W_Z, j] = st[2]
    work[W_XR, j] = st[3]
    work[W_EIN, j] = st[4]
    work[W_EIN2, j] = st[5]
    work[W_EHEAT, j] = st[6]
    work[W_EHEAT2, j] = st[7]
    work[W_EOUT, j] = st[8]
    work[W_FSUM, j] = st[9]
    work[W_EMECH, j] = st[10]
    work[W_FF, j] = st[11]


@njit(inline="always")
def _dual_shaft(params, work, state, h, j, t_amb, drag):
    """Shaft coefficients of dual drive ``j`` for the channels that drive: inertia
    ``J − (2 − n) J_ch``, viscous friction plus the bypass damping of each EHA channel
    not driving, leakage ``2 k_l/n`` (one chamber of half the area carries the load);
    ``drag``: :func:`drag_factor` at ``t_amb``."""
    na = state[S_A1, j] + state[S_A2, j]
    je = params[P_J, j] - (2.0 - na) * params[P_JCH, j]
    # both EHA channels bypassed: the surface mass alone (floor for a requirement without one)
    je = je if je > 1e-6 * params[P_J, j] else 1e-6 * params[P_J, j]
    work[W_JE, j] = je
    work[W_KL, j] = 2.0 * params[P_KLEAK, j] / na if na > 0.0 else 0.0
    b = params[P_B0, j]
    if params[P_FRIC_C, j] != 0.0:
        b *= drag
    if params[P_JCH, j] > 0.0:
        b *= 0.5 * na  # an isolated EHA motor-pump takes its bearing friction along
    b += (2.0 - na) * params[P_BDAMP, j]
    hb = 0.5 * h * b / je
    work[W_C1, j] = 1.0 - hb
    work[W_C3, j] = 1.0 / (1.0 + hb)
    work[W_TA, j] = t_amb

@njit(cache=True)
def set_channels(params, ctx_state, ctx_work, j, a1, a2):
    """Channels ``a1, a2`` (1 drives, 0 damping mode) of dual drive column ``j`` from the
    next frame on. An EHA channel's rotor leaves the shaft when isolated (it keeps its
    kinetic energy, lost to the shaft) and joins it when engaged (momentum conserved,
    ``ω ← J ω/J'``, the inelastic coupling's energy a loss): booked in ``S_KADJ``."""
    n_old = ctx_state[S_A1, j] + ctx_state[S_A2, j]
    n_new = a1 + a2
    j_min = 1e-6 * params[P_J, j]  # as _dual_shaft
    j_old = max(params[P_J, j] - (2.0 - n_old) * params[P_JCH, j], j_min)
    j_new = max(params[P_J, j] - (2.0 - n_new) * params[P_JCH, j], j_min)
    w = ctx_state[S_W, j]
    w_new = w if j_new <= j_old else w * j_old / j_new
    ctx_state[S_KADJ, j] += 0.5 * j_old * w * w - 0.5 * j_new * w_new * w_new
    ctx_state[S_W, j] = w_new
    ctx_state[S_A1, j] = a1
    ctx_state[S_A2, j] = a2
    ctx_work[W_TA, j] = 0.0  # recompute the shaft coefficients at the next frame

# -- drives across lanes ---------------------------------------------------------------------
# The drives of a frame go through their sub-steps L at a time, one lane each, in loops over
# the lanes that LLVM turns into SIMD (4 lanes a vector). A lane takes the unlimited path of
# its sub-step (neither the current nor the voltage limit binds: 99.96 % of the mission's
# sub-steps) with every branch of it a select; a lane where a limit binds in any sub-step of
# the frame (or, dual channel, a channel does not drive) is flagged, and its frame is redone
# from the frame's start by the scalar sub-step (_drive_sub, _dual_sub): per sub-step a flag
# instead of a select of every state value (0.02–0.04 % of the lanes' frames are redone on the
# mission: a limit that binds binds the whole frame). Each lane computes exactly the operations of
# the scalar sub-step, in the same order (no contraction, no reassociation), so the logs are
# bit-identical to the scalar kernel's. Without a spring (k_s = 0) and with a non-zero load
# the force is F exactly in every sub-step (F + 0 x = F), so the load torque, its Coulomb
# part and the band's implicit coefficients are computed once per frame (the same values).
# Each group's state and constants live in its own flat buffer of rows L wide (constant
# offsets: LLVM sees the rows are disjoint and vectorises without run-time alias checks),
# kept over the frames of one run() call: the constants that depend on parameters only are
# written at its first frame, those of T_amb (and the channels) when they change. A group of
# fewer than L drives is padded with copies of its first lane, whose results are dropped.
# (Loading the frame's state through vectorised loops, or writing a frame's outputs through
# a view of out, measured slower than these scalar loops.)
#: lanes of a drive group
L = 8
# lane rows, single channel: state (and the limit flag), the per-frame constants, the
# spring-free path's constants, the T_amb the friction coefficients are for
(B_X, B_W, B_Z, B_XR, B_EIN, B_EHEAT, B_EOUT, B_FSUM, B_EMECH, B_LIM, B_XC, B_FE, B_KS, B_RATE,
 B_KXG, B_WMAX, B_G, B_CA, B_CB, B_HJ, B_KA, B_KPW, B_BW, B_C1, B_C2, B_IC2, B_IMAX, B_HKI, B_R,
 B_KT, B_KL, B_UMAX, B_WS, B_HJWS, B_TC, B_HBB, B_T0, B_D2B, B_KLF, B_TA) = range(40)
NB1 = 40
# dual channel (D_KEY: T_amb and the channels driving, D_KEY2: as a number 2 a1 + a2)
(D_X, D_W, D_Z, D_XR, D_E1, D_E2, D_Q1, D_Q2, D_EOUT, D_FSUM, D_EMECH, D_FF, D_LIM, D_XC, D_FE,
 D_KS, D_RATE, D_KXG, D_WMAX, D_G, D_CA, D_CB, D_HJ, D_KA2, D_KPW, D_KB5, D_KD, D_DD, D_IDD,
 D_C1, D_IMAX, D_HKI, D_R1, D_R2, D_KT, D_KL, D_U1, D_U2, D_EPS, D_WS, D_HJWS, D_BOTH, D_TC,
 D_HBB, D_T0, D_DDB, D_KLF, D_KEY, D_KEY2) = range(49)
NB2 = 49


@njit(inline="always")
def _torque_lane(w, tl, ca, cb, ws, hjws):
    """:func:`_load_torque` with selects instead of branches (the same values)."""
    tc = cb * abs(tl)
    t0 = ca * tl
    tle = t0 + tc if w >= ws else (t0 - tc if w <= -ws else t0)
    hb = 0.0 if ((w >= ws) | (w <= -ws)) else hjws * tc
    return tle, hb


@njit(inline="always")
def _torque_consts(fe, g, ca, cb, hjws):
    """The parts of :func:`_load_torque` for a constant force ``fe``: ``c_b |T_L|``,
    ``c_a T_L`` and the band's implicit term."""
    tl = fe * g
    tc = cb * abs(tl)
    return tc, ca * tl, hjws * tc


@njit(inline="always")
def _drive_lane(b, ln, h, fast):
    """One lane of :func:`_drive_lanes`, one sub-step (its unlimited path)."""
    # _drive_sub's unlimited path (the same operations in the same order)
    x = b[B_X * L + ln]
    w = b[B_W * L + ln]
    z = b[B_Z * L + ln]
    xr = b[B_XR * L + ln]
    g = b[B_G * L + ln]
    xr1 = xr + _clip(b[B_XC * L + ln] - xr, b[B_RATE * L + ln])
    wr = _clip(b[B_KXG * L + ln] * (xr1 - x), b[B_WMAX * L + ln])
    kpw = b[B_KPW * L + ln]
    bwr = b[B_BW * L + ln] * wr
    if fast:
        # (selects of a loaded value against a computed one: LLVM turns a select of two
        # loads into a load from a selected address, a gather, and would not vectorise)
        f = b[B_FE * L + ln]
        ws = b[B_WS * L + ln]
        band = (w < ws) & (w > -ws)
        tc = b[B_TC * L + ln]
        tle = b[B_T0 * L + ln] + (tc if w >= ws else (-tc if w <= -ws else 0.0))
        hb = b[B_HBB * L + ln] if band else 0.0
        c0 = w * (b[B_C1 * L + ln] - hb) - b[B_HJ * L + ln] * tle
        d2 = b[B_D2B * L + ln] if band else b[B_C2 * L + ln] + 0.0
        klf = b[B_KLF * L + ln]
    else:
        f = b[B_FE * L + ln] + b[B_KS * L + ln] * x
        tle, hb = _torque_lane(w, f * g, b[B_CA * L + ln], b[B_CB * L + ln], b[B_WS * L + ln],
                               b[B_HJWS * L + ln])
        c0 = w * (b[B_C1 * L + ln] - hb) - b[B_HJ * L + ln] * tle
        dv = 1.0 / (b[B_IC2 * L + ln] + hb)
        d2 = b[B_C2 * L + ln] if hb == 0.0 else dv
        klf = b[B_KL * L + ln] * f
    w1 = (c0 + b[B_KA * L + ln] * (kpw * bwr + z)) * d2
    i = kpw * (bwr - w1) + z
    r = b[B_R * L + ln]
    kt = b[B_KT * L + ln]
    u = r * i + kt * w1
    lim = (abs(i) > b[B_IMAX * L + ln]) | (abs(u) > b[B_UMAX * L + ln])
    z1 = z + b[B_HKI * L + ln] * (wr - w1)
    wm = 0.5 * (w + w1)
    ui = i * (r * i + kt * wm)
    e_in = b[B_EIN * L + ln]
    e_heat = b[B_EHEAT * L + ln]
    e_mech = b[B_EMECH * L + ln]
    e_out = b[B_EOUT * L + ln]
    f_sum = b[B_FSUM * L + ln]
    v = g * wm - klf
    b[B_X * L + ln] = x + h * v
    b[B_W * L + ln] = w1
    b[B_Z * L + ln] = z1
    b[B_XR * L + ln] = xr1
    b[B_EIN * L + ln] = e_in + (ui if ui > 0.0 else 0.0)
    b[B_EHEAT * L + ln] = e_heat + i * i
    b[B_EMECH * L + ln] = e_mech + kt * i * wm
    b[B_EOUT * L + ln] = e_out + f * v
    b[B_FSUM * L + ln] = f_sum + f
    # a limit bound in this sub-step: the lane's frame is redone by the scalar sub-step
    b[B_LIM * L + ln] = 1.0 if lim else b[B_LIM * L + ln]


@njit(cache=True, error_model="numpy")
def _drive_lanes(params, work, k_spring, h, nsub, j0, nl, b, first):
    """Single-channel drives ``j0 .. j0 + nl − 1`` (``nl ≤ L``) over the frame's sub-steps,
    one lane each (see the block comment above); state in and out through ``work``, the
    group's buffer ``b`` (filled at the ``first`` frame of a run() call)."""
    fast = True
    for ln in range(L):
        j = j0 + ln if ln < nl else j0
        if first:
            (xc, fe, ks, rate, kxg, wmax, g, ca, cb, hj, ka, kpw, bw, c1, c2, c3, imax, hki, r, kt,
             _h, kl, umax, c4, kar, ir, ws, hjws, ic2, ic3, ic4) = _drive_consts(
                params, j, h, work[W_XC, j], work[W_FE, j], k_spring[j], work[W_C1, j],
                work[W_C2, j], work[W_C3, j], work[W_RT, j], work[W_C4, j])
            b[B_KS * L + ln] = ks
            b[B_RATE * L + ln] = rate
            b[B_KXG * L + ln] = kxg
            b[B_WMAX * L + ln] = wmax
            b[B_G * L + ln] = g
            b[B_CA * L + ln] = ca
            b[B_CB * L + ln] = cb
            b[B_HJ * L + ln] = hj
            b[B_KA * L + ln] = ka
            b[B_KPW * L + ln] = kpw
            b[B_BW * L + ln] = bw
            b[B_IMAX * L + ln] = imax
            b[B_HKI * L + ln] = hki
            b[B_KT * L + ln] = kt
            b[B_KL * L + ln] = kl
            b[B_UMAX * L + ln] = umax
            b[B_WS * L + ln] = ws
            b[B_HJWS * L + ln] = hjws
            b[B_TA * L + ln] = math.nan
        if b[B_TA * L + ln] != work[W_TA, j]:
            # friction coefficients of a new T_amb (as _drive_consts forms them)
            b[B_TA * L + ln] = work[W_TA, j]
            b[B_C1 * L + ln] = work[W_C1, j]
            b[B_C2 * L + ln] = work[W_C2, j]
            b[B_IC2 * L + ln] = 1.0 / work[W_C2, j]
        b[B_X * L + ln] = work[W_X, j]
        b[B_W * L + ln] = work[W_W, j]
        b[B_Z * L + ln] = work[W_Z, j]
        b[B_XR * L + ln] = work[W_XR, j]
        for c in range(B_EIN, B_LIM + 1):
            b[c * L + ln] = 0.0
        fe = work[W_FE, j]
        b[B_XC * L + ln] = work[W_XC, j]
        b[B_FE * L + ln] = fe
        b[B_R * L + ln] = work[W_RT, j]
        fast = fast and b[B_KS * L + ln] == 0.0 and fe != 0.0
    if fast:
        for ln in range(L):
            tc, t0, hbb = _torque_consts(b[B_FE * L + ln], b[B_G * L + ln], b[B_CA * L + ln],
                                         b[B_CB * L + ln], b[B_HJWS * L + ln])
            b[B_TC * L + ln] = tc
            b[B_T0 * L + ln] = t0
            b[B_HBB * L + ln] = hbb
            b[B_D2B * L + ln] = b[B_C2 * L + ln] if hbb == 0.0 else 1.0 / (b[B_IC2 * L + ln] + hbb)
            fast = fast and t0 != 0.0
            b[B_KLF * L + ln] = b[B_KL * L + ln] * b[B_FE * L + ln]
    for _ in range(nsub):
        if fast:
            for ln in range(L):
                _drive_lane(b, ln, h, True)
        else:
            for ln in range(L):
                _drive_lane(b, ln, h, False)
    for ln in range(nl):
        if b[B_LIM * L + ln] != 0.0:
            # a limit bound: the frame again from its start, by the scalar sub-step
            j = j0 + ln
            s = (work[W_X, j], work[W_W, j], work[W_Z, j], work[W_XR, j], 0.0, 0.0, 0.0, 0.0, 0.0)
            p = _drive_consts(params, j, h, work[W_XC, j], work[W_FE, j], k_spring[j], work[W_C1, j],
                              work[W_C2, j], work[W_C3, j], work[W_RT, j], work[W_C4, j])
            for _ in range(nsub):
                s = _drive_sub(s, p)
            _drive_store(work, j, s)
    for ln in range(nl):
        if b[B_LIM * L + ln] == 0.0:
            _drive_store(work, j0 + ln, (b[B_X * L + ln], b[B_W * L + ln], b[B_Z * L + ln], b[B_XR * L + ln],
                                         b[B_EIN * L + ln], b[B_EHEAT * L + ln], b[B_EOUT * L + ln],
                                         b[B_FSUM * L + ln], b[B_EMECH * L + ln]))


@njit(inline="always")
def _dual_lane(b, ln, h, fast):
    """One lane of :func:`_dual_lanes`, one sub-step (both channels driving, unlimited)."""
    # _dual_sub's path with both channels driving and free
    x = b[D_X * L + ln]
    w = b[D_W * L + ln]
    z = b[D_Z * L + ln]
    xr = b[D_XR * L + ln]
    g = b[D_G * L + ln]
    kxg = b[D_KXG * L + ln]
    wmax = b[D_WMAX * L + ln]
    eps = b[D_EPS * L + ln]
    xr1 = xr + _clip(b[D_XC * L + ln] - xr, b[D_RATE * L + ln])
    wr1 = _clip(kxg * (xr1 - x + eps), wmax)
    wr2 = _clip(kxg * (xr1 - x - eps), wmax)
    m = b[D_KB5 * L + ln] * (wr1 + wr2) + z
    d = b[D_KD * L + ln] * (wr1 - wr2)
    if fast:
        f = b[D_FE * L + ln]
        ws = b[D_WS * L + ln]
        # (selects of a loaded value against a computed one: LLVM would turn a select of
        # two loads into a load from a selected address, a gather, and not vectorise)
        band = (w < ws) & (w > -ws)
        tc = b[D_TC * L + ln]
        tle = b[D_T0 * L + ln] + (tc if w >= ws else (-tc if w <= -ws else 0.0))
        hb = b[D_HBB * L + ln] if band else 0.0
        c0 = w * (b[D_C1 * L + ln] - hb) - b[D_HJ * L + ln] * tle
        w1 = (c0 + b[D_KA2 * L + ln] * m) * (b[D_DDB * L + ln] if band else b[D_DD * L + ln] + 0.0)
        klf = b[D_KLF * L + ln]
    else:
        f = b[D_FE * L + ln] + b[D_KS * L + ln] * x
        tle, hb = _torque_lane(w, f * g, b[D_CA * L + ln], b[D_CB * L + ln], b[D_WS * L + ln],
                               b[D_HJWS * L + ln])
        c0 = w * (b[D_C1 * L + ln] - hb) - b[D_HJ * L + ln] * tle
        dv = 1.0 / (b[D_IDD * L + ln] + hb)
        w1 = (c0 + b[D_KA2 * L + ln] * m) * (b[D_DD * L + ln] if hb == 0.0 else dv)
        klf = b[D_KL * L + ln] * f
    ic = m - b[D_KPW * L + ln] * w1
    i1 = ic + d
    i2 = ic - d
    r1 = b[D_R1 * L + ln]
    r2 = b[D_R2 * L + ln]
    kt = b[D_KT * L + ln]
    imax = b[D_IMAX * L + ln]
    lim = ((b[D_BOTH * L + ln] == 0.0) | (abs(i1) > imax) | (abs(i2) > imax)
           | (abs(r1 * i1 + kt * w1) > b[D_U1 * L + ln]) | (abs(r2 * i2 + kt * w1) > b[D_U2 * L + ln]))
    z1 = z + b[D_HKI * L + ln] * (0.5 * (wr1 + wr2) - w1)
    wm = 0.5 * (w + w1)
    ui1 = i1 * (r1 * i1 + kt * wm)
    ui2 = i2 * (r2 * i2 + kt * wm)
    v = g * wm - klf
    e1 = b[D_E1 * L + ln]
    e2 = b[D_E2 * L + ln]
    q1 = b[D_Q1 * L + ln]
    q2 = b[D_Q2 * L + ln]
    e_mech = b[D_EMECH * L + ln]
    ffs = b[D_FF * L + ln]
    e_out = b[D_EOUT * L + ln]
    f_sum = b[D_FSUM * L + ln]
    b[D_X * L + ln] = x + h * v
    b[D_W * L + ln] = w1
    b[D_Z * L + ln] = z1
    b[D_XR * L + ln] = xr1
    b[D_E1 * L + ln] = e1 + (ui1 if ui1 > 0.0 else 0.0)
    b[D_E2 * L + ln] = e2 + (ui2 if ui2 > 0.0 else 0.0)
    b[D_Q1 * L + ln] = q1 + i1 * i1
    b[D_Q2 * L + ln] = q2 + i2 * i2
    b[D_EMECH * L + ln] = e_mech + kt * (i1 + i2) * wm
    b[D_FF * L + ln] = ffs + kt * (i1 - i2)
    b[D_EOUT * L + ln] = e_out + f * v
    b[D_FSUM * L + ln] = f_sum + f
    b[D_LIM * L + ln] = 1.0 if lim else b[D_LIM * L + ln]


@njit(cache=True, error_model="numpy")
def _dual_lanes(params, work, state, k_spring, h, nsub, j0, nl, b, first):
    """Dual-channel drives ``j0 .. j0 + nl − 1`` (``nl ≤ L``) over the frame's sub-steps, one
    lane each: the lane path is both channels driving, neither limited (else
    :func:`_dual_sub`); buffer ``b`` as :func:`_drive_lanes`."""
    fast = True
    for ln in range(L):
        j = j0 + ln if ln < nl else j0
        key2 = 2.0 * state[S_A1, j] + state[S_A2, j]
        if first or b[D_KEY * L + ln] != work[W_TA, j] or b[D_KEY2 * L + ln] != key2:
            # the constants of the shaft and channels (T_amb or the channels driving changed)
            (xc, fe, ks, rate, kxg, wmax, g, ca, cb, hj, ka, kpw, bw, c1, ic3, imax, hki, r1, r2,
             kt, kl, u1, u2, a1, a2, eps, ke, qeq, ws, hjws, _h, dd, kd) = _dual_consts(
                params, work, state, k_spring, h, j)
            b[D_KEY * L + ln] = work[W_TA, j]
            b[D_KEY2 * L + ln] = key2
            b[D_KS * L + ln] = ks
            b[D_RATE * L + ln] = rate
            b[D_KXG * L + ln] = kxg
            b[D_WMAX * L + ln] = wmax
            b[D_G * L + ln] = g
            b[D_CA * L + ln] = ca
            b[D_CB * L + ln] = cb
            b[D_HJ * L + ln] = hj
            b[D_KA2 * L + ln] = 2.0 * ka
            b[D_KPW * L + ln] = kpw
            b[D_KB5 * L + ln] = kpw * bw * 0.5
            b[D_KD * L + ln] = kd
            b[D_DD * L + ln] = dd
            b[D_IDD * L + ln] = 1.0 / dd
            b[D_C1 * L + ln] = c1
            b[D_IMAX * L + ln] = imax
            b[D_HKI * L + ln] = hki
            b[D_KT * L + ln] = kt
            b[D_KL * L + ln] = kl
            b[D_U1 * L + ln] = u1
            b[D_U2 * L + ln] = u2
            b[D_EPS * L + ln] = eps
            b[D_WS * L + ln] = ws
            b[D_HJWS * L + ln] = hjws
            b[D_BOTH * L + ln] = 1.0 if (a1 and a2) else 0.0
        b[D_X * L + ln] = work[W_X, j]
        b[D_W * L + ln] = work[W_W, j]
        b[D_Z * L + ln] = work[W_Z, j]
        b[D_XR * L + ln] = work[W_XR, j]
        for c in range(D_E1, D_LIM + 1):
            b[c * L + ln] = 0.0
        fe = work[W_FE, j]
        b[D_XC * L + ln] = work[W_XC, j]
        b[D_FE * L + ln] = fe
        b[D_R1 * L + ln] = work[W_RT, j]
        b[D_R2 * L + ln] = work[W_RT2, j]
        fast = fast and b[D_KS * L + ln] == 0.0 and fe != 0.0
    if fast:
        for ln in range(L):
            tc, t0, hbb = _torque_consts(b[D_FE * L + ln], b[D_G * L + ln], b[D_CA * L + ln],
                                         b[D_CB * L + ln], b[D_HJWS * L + ln])
            b[D_TC * L + ln] = tc
            b[D_T0 * L + ln] = t0
            b[D_HBB * L + ln] = hbb
            b[D_DDB * L + ln] = b[D_DD * L + ln] if hbb == 0.0 else 1.0 / (b[D_IDD * L + ln] + hbb)
            fast = fast and t0 != 0.0
            b[D_KLF * L + ln] = b[D_KL * L + ln] * b[D_FE * L + ln]
    for _ in range(nsub):
        if fast:
            for ln in range(L):
                _dual_lane(b, ln, h, True)
        else:
            for ln in range(L):
                _dual_lane(b, ln, h, False)
    for ln in range(nl):
        if b[D_LIM * L + ln] != 0.0:
            # a limit bound or a channel does not drive: the frame again, by the scalar sub-step
            j = j0 + ln
            s = (work[W_X, j], work[W_W, j], work[W_Z, j], work[W_XR, j], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                 0.0, 0.0)
            p = _dual_consts(params, work, state, k_spring, h, j)
            for _ in range(nsub):
                s = _dual_sub(s, p)
            _dual_store(work, j, s)
    for ln in range(nl):
        if b[D_LIM * L + ln] == 0.0:
            _dual_store(work, j0 + ln, (b[D_X * L + ln], b[D_W * L + ln], b[D_Z * L + ln], b[D_XR * L + ln],
                                        b[D_E1 * L + ln], b[D_E2 * L + ln], b[D_Q1 * L + ln], b[D_Q2 * L + ln],
                                        b[D_EOUT * L + ln], b[D_FSUM * L + ln], b[D_EMECH * L + ln],
                                        b[D_FF * L + ln]))


def _at(a, k, u):
    """Input ``u`` of frame ``k``: ``a[k, u]`` of a series, ``a[u]`` of one frame (1-D)."""
    return a[u] if a.ndim == 1 else a[k, u]


@overload(_at, inline="always")
def _at_impl(a, k, u):
    if a.ndim == 1:
        return lambda a, k, u: a[u]
    return lambda a, k, u: a[k, u]


def _frames(a):
    """Frames of an input: its rows, or 1 for one frame's 1-D inputs."""
    return 1 if a.ndim == 1 else a.shape[0]


@overload(_frames, inline="always")
def _frames_impl(a):
    if a.ndim == 1:
        return lambda a: 1
    return lambda a: a.shape[0]


def lane_words(n: int) -> int:
    """Words of the lane buffers (:func:`run`) a plant of ``n`` actuators needs at most,
    whatever its mix: ``L`` lanes of ``NQ`` rows per SHA group, ``NB1`` per drive group,
    ``NB2`` per dual-drive group, each kind's groups ``ceil(count/L)``."""
    # (NB2 words an actuator bounds every kind's rows only while no kind has more rows)
    assert max(NQ, NB1) <= NB2
    return NB2 * n + (NQ + NB1 + NB2) * (L - 1)


@njit(cache=True)
def step1(ctx, n_sha, dt, nsub, x_cmd, load, t_amb, out):
    """One frame with 1-D inputs (the co-simulation call: fewest arguments to unbox)."""
    n = ctx.shape[1]
    if x_cmd.shape[0] != n or load.shape[0] != n or t_amb.shape[0] != n:
        return SHAPE
    # (1-D inputs straight into run(): a reshape is a helper call per array)
    return run(ctx, n_sha, dt, nsub, x_cmd, load, t_amb, out)


@njit(cache=True, boundscheck=False)
def run(ctx, n_sha, dt, nsub, x_cmd, load, t_amb, out):  # noqa: C901
    """Advance all actuators over ``x_cmd.shape[0]`` frames; see module doc.

    Layout: one context array ``ctx`` (fewer arguments to unbox per call) holding, one
    column per actuator in kernel order (SHA actuators first, ``j < n_sha``), the rows
    ``params[p]`` (``p < NP``), ``state`` (from ``R_STATE``), scratch ``work`` (from
    ``R_WORK``), the user column ``order`` of each kernel actuator (``R_ORDER``; inputs are
    read and outputs written in user order) and the spring stiffness (``R_SPRING``).
    Independent actuators are interleaved so that they overlap in the CPU pipeline instead
    of each waiting on its own serial chain: three or more SHA with unlimited pumps and
    every chamber active, and the EMA/EHA, go ``L`` at a time through all the sub-steps of
    a frame, one SIMD lane each (:func:`_sha_frames`, :func:`_drive_lanes`,
    :func:`_dual_lanes`); otherwise (a finite pump, whose pressure the SHA share every
    sub-step; a chamber in bypass) the sub-steps are the outer loop and the SHA the inner.

    Returns 0, or ``code + 4 k`` (code 1 x_cmd, 2 load, 3 T_amb) for the first
    non-finite input in frame ``k`` (nothing is advanced then).
    """
    params = ctx[:NP]
    state = ctx[R_STATE:R_STATE + NS]
    work = ctx[R_WORK:R_WORK + NW]
    order = ctx[R_ORDER]
    k_spring = ctx[R_SPRING]
    m = _frames(x_cmd)
    n = params.shape[1]
    if n_sha < 0 or n_sha > n or nsub < 1:
        return SHAPE
    h = dt / nsub
    idt = 1.0 / dt
    # dual-channel drives come last in kernel order (from column jd on)
    jd = n
    for j in range(n - 1, n_sha - 1, -1):
        if params[P_NCH, j] == 2.0:
            jd = j
    isub = 1.0 / nsub
    # the drive groups' lane buffers (one per group, kept over the frames of this call) and
    # the scratch of the SHA lanes: in the context's rows past NCTX (empty_context makes
    # room for them: no allocation per call, i.e. per co-simulation frame), else allocated
    g1 = (jd - n_sha + L - 1) // L
    nlane = (g1 * NB1 + (n - jd + L - 1) // L * NB2) * L
    nlb = NQ * L * ((n_sha + L - 1) // L)
    persist = (ctx.shape[0] - NCTX) * n >= nlane + nlb
    if persist:
        flat = ctx.reshape(ctx.size)
        lane = flat[NCTX * n:NCTX * n + nlane]
        lbuf = flat[NCTX * n + nlane:NCTX * n + nlane + nlb]
    else:
        lane = np.empty(nlane)
        lbuf = np.empty(nlb)
    # The lanes' constant rows (parameters, sub-step, spring) are kept in the context from
    # call to call, one co-simulation frame to the next, while built for this sub-step;
    # Plant clears W_LCD/W_LCS (lanes_stale) when it changes a parameter or the spring.
    dfill = not persist or work[W_LCD, 0] != h  # the drive groups' (at this call's first frame)
    lfill = not persist or work[W_LCS, 0] != h  # the SHA lanes' (also after a configuration change)
    for k in range(m):
        for j in range(n):
            if not math.isfinite(_at(x_cmd, k, j)):
                return BAD_XCMD + 4 * k
            if not math.isfinite(_at(load, k, j)):
                return BAD_LOAD + 4 * k
            ta = _at(t_amb, k, j)
            if not (math.isfinite(ta) and ta > 0.0):
                return BAD_TAMB + 4 * k
    # Three or more SHA with unlimited pumps and every chamber active go as lanes through every
    # frame of the call (_sha_frames), before the drives' frames: an unlimited pump holds its
    # system at the rated pressure, so the mode valves stay open, the chamber configuration is
    # the call's and the SHA are independent of each other and of the drives. (The lanes'
    # sub-step is one chain of two roots and a division for all of them, both edge regimes
    # evaluated: one or two SHA go faster through the frame loop's per-SHA sub-steps, 7 mixed
    # actuators with 2 SHA 0.43 s a 40-min mission against 0.47 s as lanes.)
    ns = n_sha  # the SHA the frame loop below advances (none when the lanes did)
    if m > 0 and n_sha >= 3 and not params[P_CLINE, 0] > 0.0 and not params[P_CLINE2, 0] > 0.0:
        for md in (S_MD1, S_MD2):
            if state[md, 0] != 1.0:
                state[md, 0] = 1.0
                work[W_SCF, 0] = 0.0
        if work[W_SCF, 0] != h:
            _sha_configure(params, work, state, n_sha, h)
            lfill = True
        lanes = work[W_SPL, 0] != 0.0
        for j in range(n_sha):
            lanes = lanes and _sha_lane_ok(work, j)
        if lanes:
            if lfill:
                for j in range(0, n_sha, L):
                    _sha_lanes_consts(params, work, k_spring, j, min(L, n_sha - j), params[P_DPST, 0],
                                      lbuf[j * NQ:(j + L) * NQ])
                if persist:
                    work[W_LCS, 0] = h
            _sha_frames(params, state, work, order, h, dt, nsub, n_sha, x_cmd, load, t_amb, out, lbuf)
            ns = 0
    j_lo = n_sha - ns  # first column of the frame loop
    # (the work rows indexed in place, work[W_*, j]: a view of a row is an atomic reference-count
    # increment and decrement, ≈ 12 ns, and there were 30 of them a call, i.e. a co-simulation
    # frame. W_TA: the T_amb the friction coefficients c1..c3 were computed for (0: none);
    # W_H, W_DT: the sub-step and frame the cached coefficients are for; W_SQ1 is zeroed at
    # reset and after each frame.)
    # without a spring the force is constant over a frame: the work is F dx exactly and the
    # mean force F (the per-sub-step sums then only differ by round-off)
    spring = False
    for j in range(n):
        if k_spring[j] != 0.0:
            spring = True
    for j in range(n_sha, n):
        if work[W_H, j] != h or work[W_DT, j] != dt:
            # thermal decay over a frame of a drive (constant conductance); c1..c3 depend
            # on h: recompute them at the next frame
            work[W_DEC, j] = math.exp(-dt * params[P_TH_G, j] / params[P_TH_C, j])
            if params[P_OIL_C, j] > 0.0:
                work[W_DECO, j] = math.exp(-dt * params[P_OIL_G, j] / params[P_OIL_C, j])
            work[W_H, j] = h
            work[W_DT, j] = dt
            work[W_TA, j] = 0.0
    # the screw's drag factor (two powers and a logarithm) of the last T_amb it was taken
    # at: the actuators of a frame share the bay temperature
    t_drag = math.nan
    f_drag = 1.0
    # (no frame loop when the SHA lanes were the whole plant: even with nothing to advance, its
    # iteration cost 105 ns, a tenth of a frame of 7 SHA)
    for k in range(m if j_lo < n else 0):
        # frame set-up: inputs, state, temperature-dependent coefficients
        for j in range(j_lo, n):
            u = int(order[j])
            work[W_XC, j] = _at(x_cmd, k, u)
            work[W_FE, j] = _at(load, k, u)
            work[W_X, j] = state[S_X, j]
            work[W_W, j] = state[S_W, j]
            work[W_Z, j] = state[S_Z, j]
            work[W_XR, j] = state[S_XR, j]
            work[W_EIN, j] = 0.0
            work[W_EIN2, j] = 0.0
            work[W_EHEAT2, j] = 0.0
            work[W_FF, j] = 0.0
            work[W_EOUT, j] = 0.0
            work[W_EHEAT, j] = 0.0
            work[W_FSUM, j] = 0.0
            work[W_EMECH, j] = 0.0
            if n_sha <= j < jd and _at(t_amb, k, u) != work[W_TA, j]:
                work[W_TA, j] = _at(t_amb, k, u)
                b = params[P_B0, j]
                if params[P_FRIC_C, j] != 0.0:
                    if _at(t_amb, k, u) != t_drag:
                        t_drag, f_drag = _at(t_amb, k, u), drag_factor(_at(t_amb, k, u))
                    b *= f_drag
                hb = 0.5 * h * b / params[P_J, j]
                ka = h * params[P_KT, j] / params[P_J, j]
                work[W_C1, j] = 1.0 - hb
                work[W_C2, j] = 1.0 / (1.0 + hb + ka * params[P_KPW, j])
                work[W_C3, j] = 1.0 / (1.0 + hb)
            if j >= jd:
                # dual channel: a switch-over that is due, then the shaft of the channels
                # that drive (inertia, bypass damping, leakage) and each winding's R(T)
                if state[S_SWC, j] != 0.0 and state[S_SWT, j] <= 1e-9 * dt:
                    c = state[S_SWC, j]
                    state[S_SWC, j] = 0.0
                    set_channels(params, state, work, j, 1.0 if c == 1.0 else state[S_A1, j],
                                 1.0 if c == 2.0 else state[S_A2, j])
                    work[W_W, j] = state[S_W, j]
                if _at(t_amb, k, u) != work[W_TA, j]:
                    if _at(t_amb, k, u) != t_drag:
                        t_drag, f_drag = _at(t_amb, k, u), drag_factor(_at(t_amb, k, u))
                    _dual_shaft(params, work, state, h, j, _at(t_amb, k, u), f_drag)
                work[W_RT, j] = params[P_R, j] * (state[S_T, j] - T_CU0_K) * (1.0 / (T_R_REF_K - T_CU0_K))
                work[W_RT2, j] = params[P_R, j] * (state[S_T2, j] - T_CU0_K) * (1.0 / (T_R_REF_K - T_CU0_K))
            elif j >= n_sha:
                # copper resistance at the winding temperature of the frame start
                # (tau_th >> dt); the voltage-limited step's coefficient follows it
                rt = params[P_R, j] * (state[S_T, j] - T_CU0_K) * (1.0 / (T_R_REF_K - T_CU0_K))
                work[W_RT, j] = rt
                work[W_C4, j] = 1.0 / (1.0 / work[W_C3, j] + h * params[P_KT, j] * params[P_KT, j] / (params[P_J, j] * rt))
        # SHA oil viscosity at the frame-start oil temperature: leakage ∝ Δp/ν,
        # laminar-transition pressure of the metering edges ∝ ν²
        for j in range(ns):
            nu = _oil_viscosity_m2_s(params, j, state[S_T, j])
            work[W_C1, j] = params[P_LK_NU, j] / nu
            work[W_C2, j] = params[P_KCR, j] * nu * nu
        # hydraulic systems: pressures, mode valves (frame-start pressure, with hysteresis;
        # a mode valve's spool takes tens of ms, longer than a frame), per-SHA constants
        ps = 0.0
        ps2 = 0.0
        pt = 0.0
        lim1 = False
        lim2 = False
        if ns > 0:
            ps = state[S_PS, 0]
            ps2 = state[S_PS2, 0]
            lim1 = params[P_CLINE, 0] > 0.0
            lim2 = params[P_CLINE2, 0] > 0.0
            pt = params[P_PS, 0] - params[P_DPST, 0]
            for sy in range(2):
                lim = lim2 if sy else lim1
                dk = (ps2 if sy else ps) - pt
                md = state[S_MD2 if sy else S_MD1, 0]
                if lim and dk < MODE_OFF_PA:
                    md = 0.0
                elif dk >= MODE_ON_PA or not lim:
                    md = 1.0
                if md != state[S_MD2 if sy else S_MD1, 0]:
                    state[S_MD2 if sy else S_MD1, 0] = md
                    work[W_SCF, 0] = 0.0
            if work[W_SCF, 0] != h:
                # (only when a mode valve, a failure or the sub-step changed)
                _sha_configure(params, work, state, n_sha, h)
                work[W_LCS, 0] = 0.0  # the lanes' constant rows were for the old configuration
            plain = work[W_SPL, 0] != 0.0 and not (lim1 or lim2)
            s1 = SUPPLY_COLUMNS[0]
            s2 = SUPPLY_COLUMNS[1]
            qmax1, gp1, cl1, ak1, ap1 = (params[s1[0], 0], params[s1[1], 0], params[s1[2], 0],
                                         params[s1[3], 0], params[s1[4], 0])
            qmax2, gp2, cl2, ak2, ap2 = (params[s2[0], 0], params[s2[1], 0], params[s2[2], 0],
                                         params[s2[3], 0], params[s2[4], 0])
        else:
            qmax1 = gp1 = cl1 = ak1 = ap1 = qmax2 = gp2 = cl2 = ak2 = ap2 = 0.0
            plain = True
        pn = params[P_PS, 0] if n_sha > 0 else 0.0
        dnom = params[P_DPST, 0] if n_sha > 0 else 0.0
        ep1 = 0.0  # pump work and energy delivered this frame, per system [J]
        ep2 = 0.0
        ed1 = 0.0
        ed2 = 0.0
        for _ in range(nsub if ns > 0 else 0):
            qd = 0.0
            dqd = 0.0
            qd2 = 0.0
            dqd2 = 0.0
            # pressure rise of each system over the tank (the rated one when unlimited; every
            # SHA of a plant shares the supply and tank pressures, Plant checks it)
            d1 = ps - pt if lim1 else dnom
            d2 = ps2 - pt if lim2 else dnom
            d12 = d1 - d2
            for j in range(n_sha):
                x = work[W_X, j]
                f = work[W_FE, j] + k_spring[j] * x
                a = params[P_KP, j] * (work[W_XC, j] - x)
                amax = params[P_AMAX, j]
                a = _clip(a, amax)  # the (whole) valve opening; work[W_SKA, j] of it meters
                iap = work[W_SIA, j]
                w1 = work[W_SW1, j]
                # equal speeds of two active chambers: the mean of their pressure drops
                dpst = d2 + w1 * d12
                b = work[W_SB, j]
                if iap == 0.0:
                    # no chamber active: the bypass orifices damp the free rod, implicit
                    # in the new speed, m (v+ - v)/h = -F - c v+
                    v = (params[P_MASS, j] / h * work[W_W, j] - f) / b
                    work[W_W, j] = v
                    qs = 0.0
                    dp = 0.0
                    adp = 0.0
                else:
                    pl = f * iap
                    if b == 0.0:
                        # two metering edges in series: P->A and B->T (or P->B and A->T)
                        dp = dpst - pl if a >= 0.0 else dpst + pl
                        sgn = 1.0
                    else:
                        # with a load mass (and a bypassed chamber's damping), the pressure
                        # drop at the implicit new speed (below)
                        sgn = 1.0 if a >= 0.0 else -1.0
                        dp = dpst - sgn * (pl - work[W_SBM, j] * work[W_W, j])
                    adp = abs(dp)
                    am = abs(a) * work[W_SKA, j]
                    # laminar-turbulent transition of each edge (Δp_e = Δp/2, D_H = √(4A/π)):
                    # q = C_q A √(Δp/ρ) (1 + (2 p_cr/Δp)²)^(-1/4), p_cr = ρ π Re_cr² ν² / (8 C_q² A)
                    # (with a load mass the factor is taken at the sub-step's first estimate of Δp)
                    den = am * adp
                    # only when 2e4 p_cr-ish > am |dp| is r = 2 p_cr/Δp > 1e-4 (the factor differs
                    # from 1 by > 1e-9); otherwise the edges are turbulent (factor 1)
                    laminar = 2e4 * work[W_C2, j] > den and den > 0.0
                    if b == 0.0:
                        lam = 1.0
                        if laminar:
                            r = 2.0 * work[W_C2, j] / den
                            lam = 1.0 / math.sqrt(math.sqrt(1.0 + r * r))
                        sq = params[P_CQR, j] * math.sqrt(adp) * lam
                        # beyond stall the load drives the piston back into the pressure line:
                        # the flow reverses, none is drawn from (or credited to) the supply
                        q = a * work[W_SKA, j] * sq if dp >= 0.0 else -a * work[W_SKA, j] * sq
                        v = q * iap
                    else:
                        # implicit in the new speed v+: p_L = (F + c v+ + m (v+ - v)/h)/A and
                        # v+ = s k sqrt(|dp|) sign(dp) with k = λ |A_v| C_q/(sqrt(rho) A),
                        # s = sign(A_v), dp = dpst - s p_L; squared, a quadratic in v+ with the
                        # root v+ = s 2 k2 g/(k2 b + sqrt(k2^2 b^2 + 4 k2 |g|)), b = (m/h + c)/A,
                        # g = dpst - s (F/A - m v/(h A)) (the sign of dp at v+)
                        kq = am * params[P_CQR, j] * iap
                        k2 = kq * kq
                        e = 4.0 * k2 * adp
                        if laminar:
                            # λ² = (1 + r²)^(-1/2) = den/S with S = √(den² + (2 p_cr A)²): the
                            # quadratic multiplied through by S has the same root with k2 → k2 den
                            # and 4 k2 |g| → 4 k2 den |g| S; two square roots and one division
                            # instead of four divisions and three roots (the sub-step's cost)
                            cr = 2.0 * work[W_C2, j]
                            k2 = k2 * den
                            e = 4.0 * k2 * adp * math.sqrt(den * den + cr * cr)
                        den = k2 * b + math.sqrt(k2 * k2 * b * b + e)
                        v = sgn * 2.0 * k2 * dp / den if den > 0.0 else 0.0
                        # flow into the active chambers, v A: A = A_p s_A (s_A = 1 or ½ exactly,
                        # as 1/A = 1/A_p or 2/A_p), a product where v/(1/A) was a division
                        q = v * (params[P_AP, j] * work[W_SKA, j])
                        work[W_W, j] = v
                    qs = abs(q) if dp >= 0.0 else 0.0
                # leakage: laminar through the lands, ∝ (p_s − p_t)/ν, from the centred
                # value falling to 0 as the closing lands close (each valve half on its system)
                lf = 1.0 - abs(a) * params[P_IALK, j]
                lf = lf if lf > 0.0 else 0.0
                if plain:
                    # both systems at the rated pressure, every chamber active: each system
                    # gives its share of the metered flow and of the leakage alike
                    qt = qs + work[W_C1, j] * dpst * lf
                    work[W_EIN, j] += dpst * qt
                    work[W_EHEAT, j] += qt
                else:
                    ql1 = work[W_C1, j] * d1 * lf * work[W_SL1, j]
                    ql2 = work[W_C1, j] * d2 * lf * work[W_SL2, j]
                    fs = work[W_SF1, j]
                    q1 = qs * fs + ql1  # from system 1; the rest of qt from system 2
                    qt = qs + ql1 + ql2
                    work[W_EIN, j] += d2 * qt + d12 * q1
                    work[W_EHEAT, j] += qt
                    work[W_SQ1, j] += q1
                work[W_EOUT, j] += f * v
                work[W_FSUM, j] += f
                work[W_X, j] = x + h * v
                if lim1:
                    qd += q1
                    # ∂q/∂p_s of the metering flow (turbulent) and of the leakage
                    if dp > 0.0:
                        dqd += 0.5 * qs / adp * (w1 * fs)
                    if d1 > 0.0:
                        dqd += ql1 / d1
                if lim2:
                    qd2 += qt - q1
                    if dp > 0.0:
                        dqd2 += 0.5 * qs / adp * ((1.0 - w1) * (1.0 - fs))
                    if d2 > 0.0:
                        dqd2 += ql2 / d2
            if lim1:
                ed1 += h * d1 * qd
                ps, qp = _supply_sub(ps, pt, qd, dqd, h, cl1, ak1, ap1, qmax1, gp1, pn)
                ep1 += h * (ps - pt) * qp
            if lim2:
                ed2 += h * d2 * qd2
                ps2, qp = _supply_sub(ps2, pt, qd2, dqd2, h, cl2, ak2, ap2, qmax2, gp2, pn)
                ep2 += h * (ps2 - pt) * qp
        sum1 = 0.0  # flow drawn from each system, summed over the SHA and sub-steps
        sum2 = 0.0
        # drives: L at a time, one SIMD lane each (see _drive_lanes), the dual-channel ones
        # in their own groups
        for j in range(n_sha, jd, L):
            o = (j - n_sha) // L * NB1 * L
            _drive_lanes(params, work, k_spring, h, nsub, j, min(L, jd - j), lane[o:o + NB1 * L], dfill)
        for j in range(jd, n, L):
            o = (g1 * NB1 + (j - jd) // L * NB2) * L
            _dual_lanes(params, work, state, k_spring, h, nsub, j, min(L, n - j), lane[o:o + NB2 * L], dfill)
        if dfill:
            dfill = False
            if persist:
                work[W_LCD, 0] = h
        # frame end: energies, thermal (exact exponential over the frame), outputs
        for j in range(j_lo, n):
            u = int(order[j])
            ta = _at(t_amb, k, u)
            x = work[W_X, j]
            x0 = state[S_X, j]
            # End stops, checked at the frame end: a rod driven past its travel (an air
            # load beyond what the actuator can hold) is stopped there; its motion and
            # rotor speed end, and the impact is a loss (the work is F times the travel).
            stopped = False
            if x > params[P_XMAX, j]:
                x = params[P_XMAX, j]
                stopped = True
            elif x < params[P_XMIN, j]:
                x = params[P_XMIN, j]
                stopped = True
            if stopped:
                work[W_X, j] = x
                work[W_W, j] = 0.0
                work[W_XR, j] = x
            v = (x - x0) * idt
            gth = params[P_TH_G, j]
            f_avg = work[W_FSUM, j] * isub if (spring or j < n_sha) else work[W_FE, j]
            p1 = p2 = tw1 = tw2 = ff = math.nan  # per-channel outputs: dual drives only
            if j < n_sha:
                e_in = h * work[W_EIN, j]
                e_out = f_avg * (x - x0) if stopped else h * work[W_EOUT, j]
                q_avg = work[W_EHEAT, j] * isub
                # the piston's (and surface's) kinetic energy; with no mass the frame-average
                # speed is kept (the state of a massless piston is its position alone)
                mass = params[P_MASS, j]
                w = work[W_W, j] if mass != 0.0 else v
                kin = 0.5 * mass * w * w
                dkin = kin - 0.5 * mass * state[S_W, j] * state[S_W, j]
                gf = params[P_FLOW_HC, j] * q_avg
                gt = gth + gf
                t_eq = ((e_in - e_out - dkin) * idt + gth * ta + gf * params[P_T_SUP, j]) / gt
                t = t_eq + (state[S_T, j] - t_eq) * _exp(-dt * gt / params[P_TH_C, j])
                t_w = math.nan
                t_o = t
                state[S_T, j] = t
                state[S_W, j] = w
                state[S_XR, j] = work[W_XC, j]
                p_dc = 0.0
            else:
                dual = j >= jd
                jm = work[W_JE, j] if dual else params[P_J, j]
                w = work[W_W, j]
                kin = 0.5 * jm * w * w
                dkin = kin - 0.5 * jm * state[S_W, j] * state[S_W, j]
                e_in = h * params[P_IETA_REU, j] * work[W_EIN, j]
                e_out = h * work[W_EOUT, j] if (spring and not stopped) else f_avg * (x - x0)
                i2 = h * work[W_EHEAT, j] * idt  # frame-mean i^2
                t_eq = ta + work[W_RT, j] * i2 / gth
                t = t_eq + (state[S_T, j] - t_eq) * work[W_DEC, j]
                # Thermal runaway: the copper loss grows with temperature by
                # R_ref i^2/(T_R_REF - T_CU0) per K; when that exceeds the conductance to
                # the bay there is no equilibrium at this current. Booked, not hidden.
                if params[P_R, j] * i2 * (1.0 / (T_R_REF_K - T_CU0_K)) >= gth:
                    state[S_RUN, j] += dt
                t_w = t
                t1 = t
                if dual:
                    # the shaft energy a channel change took away (S_KADJ) is a loss; the
                    # second channel's energy, copper loss and winding node
                    dkin -= state[S_KADJ, j]
                    state[S_KADJ, j] = 0.0
                    e_in2 = h * params[P_IETA_REU, j] * work[W_EIN2, j]
                    i2 = h * work[W_EHEAT2, j] * idt
                    t_eq = ta + work[W_RT2, j] * i2 / gth
                    tw2 = t_eq + (state[S_T2, j] - t_eq) * work[W_DEC, j]
                    if params[P_R, j] * i2 * (1.0 / (T_R_REF_K - T_CU0_K)) >= gth:
                        state[S_RUN, j] += dt
                    state[S_T2, j] = tw2
                    tw1 = t
                    p1 = e_in * idt
                    p2 = e_in2 * idt
                    ff = work[W_FF, j] * isub * 0.5 / params[P_G, j]
                    e_in += e_in2
                    if tw2 > t:
                        t = tw2
                        t_w = tw2
                    if state[S_SWC, j] != 0.0:
                        state[S_SWT, j] -= dt  # an active-standby take-over counts down
                t_o = math.nan
                if params[P_OIL_C, j] > 0.0:
                    # EHA oil node: the mechanical losses past the air gap (bearing
                    # friction, pump torque loss, leakage and throttling) heat the oil
                    q_oil = (h * work[W_EMECH, j] - e_out - dkin) * idt
                    to_eq = ta + q_oil / params[P_OIL_G, j]
                    t_o = to_eq + (state[S_TOIL, j] - to_eq) * work[W_DECO, j]
                    state[S_TOIL, j] = t_o
                    if t_o - params[P_LIM_O, j] > t_w - params[P_LIM_W, j]:
                        t = t_o  # temperature_K: the node nearest its limit
                q_avg = 0.0
                state[S_T, j] = t1
                state[S_W, j] = w
                state[S_XR, j] = work[W_XR, j]
                p_dc = e_in * idt
            state[S_X, j] = x
            state[S_Z, j] = ps if j < n_sha else work[W_Z, j]
            if j < n_sha:
                state[S_PS2, j] = ps2
                q1 = work[W_SF1, j] * work[W_EHEAT, j] if plain else work[W_SQ1, j]
                q2 = work[W_EHEAT, j] - q1  # system 2's share of the flow drawn
                sum1 += q1
                sum2 += q2
                work[W_SQ1, j] = 0.0
                out[O_Q1, k, u] = q1 * isub
                out[O_Q2, k, u] = q2 * isub
                out[O_P1, k, u] = ps
                out[O_P2, k, u] = ps2 if params[P_NCH, j] == 2.0 else math.nan
            else:
                out[O_Q1, k, u] = 0.0
                out[O_Q2, k, u] = 0.0
                out[O_P1, k, u] = math.nan
                out[O_P2, k, u] = math.nan
                out[O_PP1, k, u] = math.nan
                out[O_PP2, k, u] = math.nan
            out[O_X, k, u] = x
            out[O_V, k, u] = v
            out[O_F, k, u] = f_avg
            out[O_PIN, k, u] = e_in * idt
            out[O_POUT, k, u] = e_out * idt
            out[O_PLOSS, k, u] = (e_in - e_out - dkin) * idt
            out[O_T, k, u] = t
            out[O_Q, k, u] = q_avg
            out[O_DC, k, u] = p_dc
            out[O_KIN, k, u] = kin
            out[O_TW, k, u] = t_w
            out[O_TO, k, u] = t_o
            out[O_CP1, k, u] = p1
            out[O_CP2, k, u] = p2
            out[O_TW1, k, u] = tw1
            out[O_TW2, k, u] = tw2
            out[O_FF, k, u] = ff
        if ns > 0:
            # an unlimited pump gives what is drawn at the nominal pressure
            if not lim1:
                ed1 = h * dnom * sum1
                ep1 = ed1
            if not lim2:
                ed2 = h * dnom * sum2
                ep2 = ed2
            _book_pumps(state, out, order, k, n_sha, idt, ep1, ep2, ed1, ed2)
    return OK


def empty_context(n: int) -> np.ndarray:
    """A zeroed context array, one column per actuator: the ``NCTX`` rows :func:`run`
    documents, then room for its lane buffers (:func:`lane_words`)."""
    return np.zeros((NCTX + (-(-lane_words(n) // n) if n else 0), n))


def lanes_stale(ctx: np.ndarray) -> None:
    """Have the next :func:`run` call rebuild the lanes' constant rows: after a change of
    ``params`` (or the spring row) between calls (the rows are kept in the context)."""
    ctx[R_WORK + W_LCD, 0] = 0.0
    ctx[R_WORK + W_LCS, 0] = 0.0


def derive(params: np.ndarray) -> None:
    """Fill the derived columns (inverses the hot loop multiplies by) in place."""
    sha = params[P_TECH] == SHA
    drv = ~sha
    params[P_IAP, sha] = 1.0 / params[P_AP, sha]
    params[P_IALK, sha] = 1.0 / params[P_ALK, sha]
    params[P_KXG, drv] = params[P_KX, drv] / params[P_G, drv]
    eta = params[P_ETA_P, drv]
    params[P_CA, drv] = 0.5 * (1.0 / eta + eta)
    params[P_CB, drv] = 0.5 * (1.0 / eta - eta)
    params[P_WS, drv] = STICTION_BAND * params[P_WMAX, drv]
    params[P_IETA_REU, drv] = 1.0 / params[P_ETA_REU, drv]
    params[P_IJ, drv] = 1.0 / params[P_J, drv]
