"""The actuator plant: any mix of sized designs stepped together by one compiled kernel.

``Plant.step`` is the co-simulation hot loop (one call per JSBSim frame); ``Plant.simulate``
runs a whole input series in one compiled call. Both write into preallocated arrays; the
``step`` result fields are views that stay valid until the next call.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import HingelineError, check_positive
from . import kernel as K
from .base import Design
from .parts import drive_kernel_row
from .sha import kernel_row as sha_kernel_row

#: Default sub-step [s]: 20 per 10 ms frame; the EMA/EHA speed loop has τ_ω = 5 ms.
SUBSTEP_S = 5.0e-4
_F8 = np.dtype(np.float64)
_FIELD_MSG = {K.BAD_XCMD: "x_cmd_m", K.BAD_LOAD: "load_N", K.BAD_TAMB: "T_amb_K"}


def _step1(*args):
    # bound lazily so that importing the package compiles (and loads) nothing
    global _step1
    _step1 = K.step1
    return K.step1(*args)


class StepOutput:
    """Outputs of one frame: 1-D views of length ``n`` (see :data:`kernel.FIELDS`)."""

    __slots__ = K.FIELDS + ("_buf",)

    def __init__(self, buf: np.ndarray):
        self._buf = buf
        for i, name in enumerate(K.FIELDS):
            object.__setattr__(self, name, buf[i, 0])

    @property
    def array(self) -> np.ndarray:
        """All fields as one ``(len(FIELDS), n)`` view, rows in :data:`kernel.FIELDS` order."""
        return self._buf[:, 0, :]

    def as_dict(self) -> dict[str, np.ndarray]:
        """Copies of the fields."""
        return {name: getattr(self, name).copy() for name in K.FIELDS}


class Plant:
    """Actuators of any technologies, in the order given, simulated together.

    Parameters
    ----------
    designs : sequence of Design
    substep_s : float
        Largest internal sub-step (default 0.5 ms); a frame ``dt`` is cut into
        ``ceil(dt/substep_s)`` equal sub-steps. Coarser sub-steps (e.g. 2.5 ms) stay stable
        (implicit speed loop) and are accurate enough for replay (see docs/actuators.md).
    stops_m : sequence of (float, float), optional
        Travel limits ``(x_min, x_max)`` [m] per design (mechanical end stops, checked at
        each frame end); default none.
    hydraulic : HydraulicSupplyParams, optional
        The supply of each hydraulic system the SHA draw from (system 1: every simplex and
        chamber 1 of every tandem; system 2: chamber 2 of every tandem): with a finite
        ``pump_flow_max_m3_s`` its pressure droops when they demand more than its pump
        delivers (compensator, accumulator, lines; :func:`.kernel._supply_sub`); default
        an unlimited pump (constant supply pressure). Per system: :meth:`set_hydraulic`,
        :meth:`set_pump_flow`.
    """

    def __init__(self, designs, substep_s: float = SUBSTEP_S, stops_m=None, hydraulic=None):
        designs = tuple(designs)
        if not designs:
            raise HingelineError("Plant: expected at least one design")
        for i, d in enumerate(designs):
            if not isinstance(d, Design):
                raise HingelineError(f"Plant: designs[{i}]: expected a Design, got {type(d).__name__}")
        self.designs = designs
        self.n = len(designs)
        self.substep_s = check_positive("substep_s", substep_s)
        # kernel order: SHA first (one branch-free loop per kind), dual-channel drives last;
        # order[j] = user index
        self._order = np.array(
            sorted(range(self.n), key=lambda i: (designs[i].technology != "sha", _channels(designs[i]) == 2)),
            dtype=np.int64,
        )
        self._n_sha = sum(d.technology == "sha" for d in designs)
        self._ctx = K.empty_context(self.n)
        self.params = self._ctx[: K.NP]
        for j, i in enumerate(self._order):
            d = designs[i]
            (sha_kernel_row if d.technology == "sha" else drive_kernel_row)(d, self.params[:, j])
        sha = self.params[K.P_TECH] == K.SHA
        for c in (K.P_PS, K.P_DPST):
            if np.any(self.params[c, sha] != self.params[c, sha][:1]):
                raise HingelineError("Plant: the SHA of one plant must share their supply and tank pressures "
                                     "(they draw from the same hydraulic systems)")
        self.hydraulic = hydraulic
        self._hyd = [None, None]  # per system
        if hydraulic is not None and self._n_sha:
            self._set_supply(hydraulic, 1)
            self._set_supply(hydraulic, 2)
        K.derive(self.params)
        self.params[K.P_XMIN] = -np.inf
        self.params[K.P_XMAX] = np.inf
        if stops_m is not None:
            stops = np.asarray(stops_m, dtype=float)
            if stops.shape != (self.n, 2) or not np.all(stops[:, 0] < stops[:, 1]):
                raise HingelineError(f"stops_m: expected {self.n} pairs (x_min < x_max) [m]")
            self.params[K.P_XMIN] = stops[self._order, 0]
            self.params[K.P_XMAX] = stops[self._order, 1]
        self.stops_m = None if stops_m is None else [tuple(r) for r in np.asarray(stops_m, float)]
        self._ctx[K.R_ORDER] = self._order
        self._state = self._ctx[K.R_STATE : K.R_STATE + K.NS]
        self._buf = np.zeros((K.NO, 1, self.n))
        self._out = StepOutput(self._buf)
        self._spring = None
        self._dt = None
        self._nsub = 1
        self.reset()

    def _set_supply(self, hyd, system: int) -> None:
        from ..supply import HydraulicSupplyParams

        if not isinstance(hyd, HydraulicSupplyParams):
            raise HingelineError(f"Plant: hydraulic: expected HydraulicSupplyParams, got {type(hyd).__name__}")
        sha = self.params[K.P_TECH] == K.SHA
        ps = self.params[K.P_PS, sha]
        if np.any(ps != ps[0]) or np.any(self.params[K.P_DPST, sha] != self.params[K.P_DPST, sha][0]):
            raise HingelineError("Plant: the SHA of one supply must share its supply and tank pressures")
        self._hyd[system - 1] = hyd
        self._write_supply(system, hyd.pump_flow_max_m3_s)

    def _write_supply(self, system: int, q_max: float) -> None:
        """The kernel's supply columns of ``system`` for its parameters and a pump flow."""
        hyd = self._hyd[system - 1]
        cols = K.SUPPLY_COLUMNS[system - 1]
        sha = self.params[K.P_TECH] == K.SHA
        K.lanes_stale(self._ctx)
        if hyd is None or math.isinf(q_max):
            # unlimited pump: constant supply pressure (the kernel's supply columns are 0)
            for c in cols:
                self.params[c, sha] = 0.0
            return
        p_nom = self.params[K.P_PS, sha][0]
        q_col, g_col, line_col, acc_col, p0_col = cols
        self.params[q_col, sha] = q_max
        # full stroke below p_nom (1 − band), zero flow at p_nom (q_max = 0: pump lost)
        self.params[g_col, sha] = q_max / (hyd.compensator_band_fraction * p_nom)
        self.params[line_col, sha] = hyd.line_oil_volume_m3 / hyd.oil_bulk_modulus_Pa
        p0 = hyd.accumulator_precharge_Pa
        self.params[acc_col, sha] = hyd.accumulator_gas_volume_m3 * p0 ** (1.0 / K.ACC_N)
        self.params[p0_col, sha] = p0

    def _check_system(self, system) -> int:
        if isinstance(system, bool) or system not in (1, 2):
            raise HingelineError(f"hydraulic system: expected 1 or 2, got {system!r}")
        if system > self.hydraulic_systems:
            raise HingelineError(f"hydraulic system {system}: this plant's SHA use "
                                 f"{self.hydraulic_systems} system(s)")
        return int(system)

    @property
    def hydraulic_systems(self) -> int:
        """Hydraulic systems the SHA of this plant draw from: 0 without SHA, 2 when one is a
        tandem (chamber k on system k), 1 when every SHA is simplex (all on system 1)."""
        if not self._n_sha:
            return 0
        return 2 if np.any(self.params[K.P_NCH, : self._n_sha] == 2.0) else 1

    def set_hydraulic(self, hydraulic, system: int | None = None) -> None:
        """Change the supply of hydraulic ``system`` (1 or 2; ``None``: every system) from
        the next frame on, keeping the state (pressure, oil in the accumulator): a failure
        case (a pump lost, the emergency pump's flow) or its recovery. ``hydraulic`` is a
        :class:`~hingeline.supply.HydraulicSupplyParams`."""
        systems = (1, 2) if system is None else (self._check_system(system),)
        if self._n_sha:
            for k in systems:
                self._set_supply(hydraulic, k)
        if system is None:
            self.hydraulic = hydraulic

    def set_pump_flow(self, system: int, q_max_m3_s: float) -> None:
        """The flow the pump(s) of hydraulic ``system`` can give from the next frame on:
        0 when its pump is lost (its accumulator carries the demand, the pressure droops,
        the chambers on it go to bypass below the mode valves' threshold), the auxiliary
        or emergency pump's flow, or ``inf`` (unlimited, constant pressure). The system's
        accumulator and lines are those of its :class:`~hingeline.supply.HydraulicSupplyParams`
        (the defaults when the plant was built without one); state is kept."""
        k = self._check_system(system)
        q = float(q_max_m3_s)
        if math.isnan(q) or q < 0.0:
            raise HingelineError(f"set_pump_flow: q_max_m3_s: expected a flow >= 0 [m3/s], got {q_max_m3_s!r}")
        if self._hyd[k - 1] is None:
            from ..supply import HydraulicSupplyParams

            self._hyd[k - 1] = HydraulicSupplyParams()
        self._write_supply(k, q)

    def system_pressure_Pa(self, system: int) -> float:
        """Supply pressure of hydraulic ``system`` at the last frame end [Pa]."""
        k = self._check_system(system)
        return float(self._state[K.S_PS if k == 1 else K.S_PS2, 0])

    def _lose_sha_channel(self, surface_index: int, channel: int) -> None:
        """Fail chamber ``channel`` (1 or 2) of the SHA at ``surface_index`` (user order)
        from the next frame on: its mode valve joins its ports through the bypass damping
        orifice and the other chamber of a tandem drives through that damping (a simplex
        becomes a damper)."""
        j = self._column(surface_index)
        i = int(surface_index)
        if self.params[K.P_TECH, j] != K.SHA:
            raise HingelineError(f"lose_channel: actuator {i} is {self.designs[i].technology}, not a SHA")
        nch = int(self.params[K.P_NCH, j])
        if isinstance(channel, bool) or channel not in range(1, nch + 1):
            raise HingelineError(f"lose_channel: channel: expected 1..{nch} for actuator {i}, got {channel!r}")
        self.params[K.P_CH1 if channel == 1 else K.P_CH2, j] = 0.0
        self._ctx[K.R_WORK + K.W_SCF, 0] = 0.0  # the kernel recomputes the chamber constants
        K.lanes_stale(self._ctx)

    def pump_energy_J(self, system: int) -> float:
        """Hydraulic work of the pump of ``system`` since reset, ``∫ (p − p_t) q_pump dt`` [J]."""
        k = self._check_system(system)
        return float(self._state[K.S_EP1 if k == 1 else K.S_EP2, 0])

    def delivered_energy_J(self, system: int) -> float:
        """Energy ``system`` delivered to the actuators since reset, ``Σ ∫ (p − p_t) q_s dt``
        [J] (the part of their ``power_in_W`` drawn from it)."""
        k = self._check_system(system)
        return float(self._state[K.S_ED1 if k == 1 else K.S_ED2, 0])

    def stored_energy_J(self, system: int) -> float:
        """Hydraulic energy stored in ``system`` above the tank pressure, from the state of its
        accumulator gas and lines (:func:`hingeline.supply.stored_energy_J`; its
        :class:`~hingeline.supply.HydraulicSupplyParams`, the defaults if none was given).
        With an unlimited pump it stays at its value at ``p_s``."""
        from ..supply import HydraulicSupplyParams, stored_energy_J

        k = self._check_system(system)
        pt = self.params[K.P_PS, 0] - self.params[K.P_DPST, 0]
        hyd = self._hyd[k - 1] or HydraulicSupplyParams()
        return float(stored_energy_J(self.system_pressure_Pa(k), pt, hyd))

    @property
    def stored_energy_total_J(self) -> float:
        """:meth:`stored_energy_J` summed over the plant's hydraulic systems (0 without SHA)."""
        return sum(self.stored_energy_J(k) for k in range(1, self.hydraulic_systems + 1))

    def jam(self, index: int) -> None:
        """Jam actuator ``index`` (user order) where it is, from the next frame on.

        Both end stops of the kernel are set to its current rod position, so the frame-end
        stop holds it there exactly whatever it is commanded or loaded with; its controller
        stops driving it, as the actuator electronics does once its monitor detects the jam
        (command and position disagree): the SHA servo valve centred (valve gain 0, only
        the centre leakage flows), the EMA/EHA speed reference 0 (position-loop gain 0:
        the speed loop holds the rotor against the load). Its energy balance stays exact:
        it does no work, what it draws is loss.
        """
        j = self._column(index)
        x = float(self._state[K.S_X, j])
        self.params[K.P_XMIN, j] = x
        self.params[K.P_XMAX, j] = x
        if self.params[K.P_TECH, j] == K.SHA:
            self.params[K.P_KP, j] = 0.0
        else:
            self.params[K.P_KXG, j] = 0.0
        K.lanes_stale(self._ctx)

    def _column(self, index) -> int:
        """The kernel column of actuator ``index`` (user order)."""
        i = int(index)
        if not 0 <= i < self.n:
            raise HingelineError(f"actuator index: expected 0..{self.n - 1}, got {index!r}")
        return int(np.flatnonzero(self._order == i)[0])

    @property
    def supply_pressure_Pa(self) -> float:
        """Pressure of hydraulic system 1 at the last frame end (nan without SHA)."""
        return float(self._state[K.S_PS, 0]) if self._n_sha else math.nan

    def __getstate__(self):
        # views (params, state, outputs) must be rebuilt on the new arrays, not copied
        return {"designs": self.designs, "substep_s": self.substep_s, "stops_m": self.stops_m,
                "hydraulic": self.hydraulic, "systems": tuple(self._hyd),
                # (the rows past NCTX are the kernel's lane scratch, rebuilt every call)
                "ctx": self._ctx[: K.NCTX].copy(),
                "channels": (self._failed.copy(), list(self._bus_powered), list(self._bus_V),
                             dict(self._standby_active))}

    def __setstate__(self, st):
        self.__init__(st["designs"], st["substep_s"], st.get("stops_m"), st.get("hydraulic"))
        self._hyd = list(st.get("systems", self._hyd))
        c = st["ctx"]
        # (rows by name: a pickle of a kernel with fewer work rows, appended at their end,
        # still loads; the order and spring rows close every pickled context)
        nw = min(c.shape[0] - 2 - K.R_WORK, K.NW)
        self._ctx[: K.R_WORK + nw] = c[: K.R_WORK + nw]
        self._ctx[K.R_ORDER] = c[-2]
        self._ctx[K.R_SPRING] = c[-1]
        K.lanes_stale(self._ctx)  # (the lane rows were not pickled)
        if "channels" in st:
            self._failed, self._bus_powered, self._bus_V, self._standby_active = st["channels"]

    # -- state -------------------------------------------------------------------------
    def reset(self, x_m=None, temp_K=None) -> None:
        """Actuators at rest at positions ``x_m`` [m] (default 0), temperatures ``temp_K``
        [K] (default 288.15 K); scalars broadcast."""
        x = self._vector("x_m", 0.0 if x_m is None else x_m)
        t = self._vector("temp_K", 288.15 if temp_K is None else temp_K)
        if np.any(t <= 0):
            raise HingelineError("temp_K: expected temperatures > 0 K")
        self._state[:] = 0.0
        self._ctx[K.R_WORK : K.R_WORK + K.NW] = 0.0
        self._state[K.S_X] = x[self._order]
        self._state[K.S_XR] = x[self._order]
        self._state[K.S_T] = t[self._order]
        self._state[K.S_TOIL] = t[self._order]
        # the SHA supplies start at their regulated pressure
        sha = self.params[K.P_TECH] == K.SHA
        self._state[K.S_PS, sha] = self.params[K.P_PS, sha]
        self._state[K.S_PS2, sha] = self.params[K.P_PS, sha]
        # channels intact and powered, buses at their nominal voltage
        self._state[K.S_T2] = t[self._order]
        self._failed = np.zeros((self.n, 2), dtype=bool)
        self._bus_powered = [True, True]
        self._bus_V = [None, None]
        self._standby_active = {}  # active-standby unit -> the channel (1/2) now driving
        for i, d in enumerate(self.designs):
            if _channels(d) == 2:
                j = self._column(i)
                standby = d.params.get("mode_standby", 0.0) == 1.0
                self._state[K.S_A1, j] = 1.0
                self._state[K.S_A2, j] = 0.0 if standby else 1.0
                if standby:
                    self._standby_active[i] = 1
        self._apply_voltages()

    def _vector(self, name, value, check=True) -> np.ndarray:
        try:
            a = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise HingelineError(f"{name}: expected numbers, got {value!r}") from None
        if a.ndim == 0:
            a = np.full(self.n, float(a))
        if a.shape != (self.n,):
            raise HingelineError(f"{name}: expected a scalar or {self.n} values, got shape {a.shape}")
        if check and not np.all(np.isfinite(a)):
            raise HingelineError(f"{name}: expected finite numbers")
        return np.ascontiguousarray(a)

    def _set_spring(self, spring_N_m) -> None:
        k = self._vector("spring_N_m", spring_N_m)
        self._ctx[K.R_SPRING] = k[self._order]
        K.lanes_stale(self._ctx)

    def _substeps(self, dt_s) -> int:
        if dt_s != self._dt:
            dt = check_positive("dt_s", dt_s)
            self._nsub = max(1, math.ceil(dt / self.substep_s - 1e-9))
            self._dt = dt
        return self._nsub

    def kernel_args(self, dt_s):
        """``(ctx, n_sha, dt, nsub, out)`` for calling :func:`kernel.step1` from another
        compiled function: the co-simulation fuses a whole frame (inputs, plant, supply,
        log row) into one call, since each call from Python costs about a microsecond.
        ``out`` is the ``(len(FIELDS), 1, n)`` buffer :attr:`StepOutput.array` views."""
        self._substeps(dt_s)
        return self._ctx, self._n_sha, self._dt, self._nsub, self._buf

    # -- hot loop ----------------------------------------------------------------------
    def step(self, dt_s, x_cmd_m, load_N, T_amb_K, spring_N_m=None) -> StepOutput:
        """Advance one frame of ``dt_s`` with inputs held over it.

        Parameters
        ----------
        dt_s : float
            Frame length [s].
        x_cmd_m, load_N, T_amb_K : numpy.ndarray of float64, shape (n,)
            Position command [m], external load force [N] (``F > 0`` resists positive
            motion), ambient (bay) temperature [K]. Other array-likes and scalars are
            converted (slower).
        spring_N_m : array_like, optional
            Extra stiffness load ``k x`` re-evaluated every sub-step (validation rigs);
            it stays in force for later calls until another value is given.

        Returns
        -------
        StepOutput
            Views into a buffer overwritten by the next call (see :mod:`.kernel` for the
            frame-average / frame-end convention of each field).
        """
        if dt_s != self._dt:
            self._substeps(dt_s)
        if spring_N_m is not None:
            self._set_spring(spring_N_m)
        if x_cmd_m.__class__ is not np.ndarray or x_cmd_m.dtype is not _F8:
            x_cmd_m = self._vector("x_cmd_m", x_cmd_m, check=False)
        if load_N.__class__ is not np.ndarray or load_N.dtype is not _F8:
            load_N = self._vector("load_N", load_N, check=False)
        if T_amb_K.__class__ is not np.ndarray or T_amb_K.dtype is not _F8:
            T_amb_K = self._vector("T_amb_K", T_amb_K, check=False)
        rc = _step1(self._ctx, self._n_sha, self._dt, self._nsub, x_cmd_m, load_N, T_amb_K,
                    self._buf)
        if rc:
            _raise(rc, self.n)
        return self._out

    def simulate(self, dt_s, x_cmd_m, load_N, T_amb_K, spring_N_m=None,
                 substep_s=None) -> dict[str, np.ndarray]:
        """Run a whole series (from the current state) in one compiled call.

        Inputs are ``(n_steps, n)`` arrays (or broadcastable to it: a ``(n_steps, 1)``
        column, an ``(n,)`` row or a scalar). Returns ``{field: (n_steps, n) array}``.
        The state is advanced, so consecutive calls continue the same run.
        ``substep_s`` overrides the plant's sub-step for this call only (e.g. 2.5e-3 for a
        replay at > 10 000x real time; accuracy in docs/actuators.md).
        """
        xc = np.asarray(x_cmd_m, dtype=float)
        if xc.ndim != 2 or xc.shape[1] != self.n:
            raise HingelineError(f"x_cmd_m: expected shape (n_steps, {self.n}), got {xc.shape}")
        m = xc.shape[0]
        xc = np.ascontiguousarray(xc)
        ld = _series("load_N", load_N, m, self.n)
        ta = _series("T_amb_K", T_amb_K, m, self.n)
        nsub = self._substeps(dt_s)
        if substep_s is not None:
            nsub = max(1, math.ceil(self._dt / check_positive("substep_s", substep_s) - 1e-9))
        if spring_N_m is not None:
            self._set_spring(spring_N_m)
        buf = np.empty((K.NO, m, self.n))
        rc = K.run(self._ctx, self._n_sha, self._dt, nsub, xc, ld, ta, buf)
        if rc:
            _raise(rc, self.n)
        return {name: buf[i] for i, name in enumerate(K.FIELDS)}

    # -- redundancy and failures (docs/actuators.md, docs/failures.md) -------------------
    def channels(self, surface_index: int) -> int:
        """Channels of actuator ``surface_index`` (user order): 2 for a dual-channel EMA/EHA."""
        return _channels(self.designs[self._index(surface_index)])

    def channel_state(self, surface_index: int) -> tuple[bool, bool]:
        """Whether each channel of a dual-channel drive drives now (False: damping mode)."""
        j = self._column(self._index(surface_index))
        return bool(self._state[K.S_A1, j]), bool(self._state[K.S_A2, j])

    def lose_channel(self, surface_index: int, channel: int) -> None:
        """Channel ``channel`` (1 or 2) of actuator ``surface_index`` (user order) fails
        from the next frame on. SHA: that tandem chamber's mode valve goes to bypass
        (:meth:`_lose_sha_channel`). Dual-channel EMA/EHA: that motor (motor-pump) channel goes
        to its damping mode (EMA windings open; EHA pump isolated, chamber bypassed through
        the damping orifice) and the other drives through it; in active-standby the standby
        takes over after the switch-over time."""
        i = self._index(surface_index)
        d = self.designs[i]
        if d.technology == "sha":
            return self._lose_sha_channel(i, channel)
        if channel not in (1, 2):
            raise HingelineError(f"channel: expected 1 or 2, got {channel!r}")
        if _channels(d) != 2:
            raise HingelineError(f"lose_channel: actuator {i} ({d.requirement.name}, {d.technology}) "
                                 "has one channel")
        self._failed[i, channel - 1] = True
        self._update_channels(i)

    def set_channel_powered(self, channel: int, powered: bool) -> None:
        """Bus (generator channel) ``channel`` powered or not: channel k of every
        dual-channel drive is fed by bus k; a single-channel drive is on bus 1 with a bus
        tie to bus 2, unpowered (current 0, windings open) only when both are lost."""
        if channel not in (1, 2):
            raise HingelineError(f"channel: expected 1 or 2, got {channel!r}")
        self._bus_powered[channel - 1] = bool(powered)
        for i in range(self.n):
            if self.designs[i].technology != "sha":
                self._update_channels(i)
        self._apply_voltages()

    def set_bus_voltage(self, U_V: float, channel: int | None = None) -> None:
        """DC voltage the drives see from the next frame on (e.g. the battery's terminal
        voltage with its sag): bus ``channel`` (1/2) or both (None). Each drive's voltage
        limit becomes ``√(3/2) m U`` (:func:`.parts.voltage_limit_V`)."""
        u = check_positive("U_V", U_V)
        if channel is not None and channel not in (1, 2):
            raise HingelineError(f"channel: expected 1, 2 or None, got {channel!r}")
        for k in (1, 2):
            if channel in (None, k):
                self._bus_V[k - 1] = u
        self._apply_voltages()

    def _apply_voltages(self) -> None:
        from .parts import voltage_limit_V

        K.lanes_stale(self._ctx)

        for i, d in enumerate(self.designs):
            if d.technology == "sha":
                continue
            j = self._column(i)
            mod = d.options.get("modulation_limit", 0.95)

            def limit(k, d=d, mod=mod):
                u = self._bus_V[k - 1]
                return d.params["voltage_limit_V"] if u is None else voltage_limit_V(u, mod)

            if _channels(d) == 2:
                self.params[K.P_UMAX, j] = limit(1)
                self.params[K.P_UMAX2, j] = limit(2)
            else:
                # on bus 1, tied to bus 2 when bus 1 is lost; no bus: no current
                if self._bus_powered[0] or self._bus_powered[1]:
                    self.params[K.P_UMAX, j] = limit(1 if self._bus_powered[0] else 2)
                    self.params[K.P_IMAX, j] = d.params["current_limit_A"]
                else:
                    self.params[K.P_UMAX, j] = np.inf
                    self.params[K.P_IMAX, j] = 0.0

    def _update_channels(self, i: int) -> None:
        """Set the channels of drive ``i`` that drive from its failures, buses and mode."""
        d = self.designs[i]
        if _channels(d) != 2:
            return
        j = self._column(i)
        ok = [not self._failed[i, k] and self._bus_powered[k] for k in (0, 1)]
        a = [self._state[K.S_A1, j], self._state[K.S_A2, j]]
        if i in self._standby_active:
            cur = self._standby_active[i]
            other = 3 - cur
            pending = self._state[K.S_SWC, j] != 0.0
            if ok[cur - 1]:
                new = [0.0, 0.0]
                new[cur - 1] = 1.0
                if pending:  # the channel taking over: keep waiting for it
                    new = a
            elif ok[other - 1]:
                # the active channel is lost: the standby takes over after the switch-over
                new = [0.0, 0.0]
                self._standby_active[i] = other
                self._state[K.S_SWC, j] = float(other)
                self._state[K.S_SWT, j] = d.params["switch_over_s"]
            else:
                new = [0.0, 0.0]
                self._state[K.S_SWC, j] = 0.0
        else:
            new = [1.0 if ok[0] else 0.0, 1.0 if ok[1] else 0.0]
        if new != a:
            _set_channels(self.params, self._state, self._ctx[K.R_WORK : K.R_WORK + K.NW], j,
                          new[0], new[1])
            K.lanes_stale(self._ctx)

    def _index(self, surface_index) -> int:
        i = surface_index
        if isinstance(i, bool) or not isinstance(i, int | np.integer) or not 0 <= i < self.n:
            raise HingelineError(f"surface_index: expected 0..{self.n - 1}, got {surface_index!r}")
        return int(i)

    @property
    def runaway_s(self) -> np.ndarray:
        """Time [s] each actuator's winding has spent with no thermal equilibrium (user
        order; 0 for the SHA): frames whose mean current makes the copper loss grow faster
        with temperature, ``R_ref i²/(T_ref + 234.5 K)``, than the bay conductance. A
        winding that runs away keeps heating in the plant; this makes it visible."""
        out = np.empty(self.n)
        out[self._order] = self._state[K.S_RUN]
        return out

    @property
    def technologies(self) -> tuple[str, ...]:
        return tuple(d.technology for d in self.designs)


def _channels(d) -> int:
    return int(d.params.get("channels", 1)) if d.technology in ("ema", "eha") else 1


def _set_channels(*args):
    # compiled on first use (importing the package compiles nothing)
    return K.set_channels(*args)


def _series(name, a, m, n) -> np.ndarray:
    b = np.asarray(a, dtype=float)
    try:
        return np.ascontiguousarray(np.broadcast_to(b, (m, n)))
    except ValueError:
        raise HingelineError(f"{name}: expected shape ({m}, {n}) or broadcastable, got {b.shape}") from None


def _raise(rc: int, n: int):
    if rc == K.SHAPE:
        raise HingelineError(f"step inputs: expected arrays of {n} values")
    code, k = rc % 4, rc // 4
    raise HingelineError(f"{_FIELD_MSG[code]}: non-finite value (or T_amb_K <= 0) at frame {k}")
