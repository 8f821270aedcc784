"""Implicit Newmark integration with a predictor-corrector iteration and step control (paper eqs. 14-16).

The problem is a matrix system A(X, V) z = rhs(X, V) (paper eq. 13): z holds the accelerations
of the Newmark DOFs X (at indices `accel_index`) and algebraic unknowns (pin forces). Over a step
h, with gamma, beta the Newmark parameters (eqs. 15, 16),

    X_{n+1} = Xp + beta h^2 a,  V_{n+1} = Vp + gamma h a,
    Xp = X_n + h V_n + h^2 (1/2 - beta) a_n,  Vp = V_n + h (1 - gamma) a_n.

Predictor: ``"taylor"`` (default) takes a_{n+1} = a_n, i.e. the Taylor expansion of X and V;
``"heun"`` is the paper's: an explicit Euler stage to t_{n+1} gives the acceleration there as the
first estimate. On this stiff film the explicit stage is far outside its stability limit (h C_b / m
>> 2), so its estimate lands far from the solution, the tangent evaluated there is poor and the
corrector cycles (measured: a 3-cycle at h = 20 us where "taylor" converges to 1e-8 in 2
iterations); it is kept for comparison with the paper. Corrector: the system is solved again and
again at the current estimate until two consecutive iterates of X agree within `tolerance` h /
max_step (at least SHORT_STEP_FLOOR, scaled per DOF by `problem.scale`): at max_step the tolerance itself, at shorter steps the
same bound on the velocities' change, gamma h |da| (beta / gamma) max_step <= tolerance scale. A
bound on X alone lets the velocities drift at short steps. At rest on the asperities (~1 us steps),
the start-up set's contact force after 0.04 s came out 71 N where converged runs give 19.6 N; with
this bound it comes out 19.65 N, in a ninth of the steps. The corrector's matrix carries the tangent
stiffness and damping of the right-hand side (bearings and shaft), A + beta h^2 Kt + gamma h Ct,
evaluated once per step at the predicted state and solved at the step's first iterate; the later
iterates are corrected by that matrix and the system's residual, z += M^-1 (rhs - A z): a
chord-Newton iteration with one LU a step (steps converge in 2.08 iterations on average, measured;
the matrix is taken again with the tangent where the iterates stop contracting on the asperities,
REFRESH_RATIO). Its fixed point is exactly the Newmark equation, but it converges at steps where
the paper's plain substitution of bearing forces diverges (that needs gamma h C_b / m < 1, i.e.
h < ~1e-5 s for these films).

The crank angle and speed are Newmark DOFs like the shaft's, integrated with the same second-order
implicit rule rather than the paper's explicit Euler: first-order Euler drifts by O(h) per
revolution in the angle, and the torque balance couples theta'' to the stiff film anyway.

A step whose iteration does not converge in `max_iterations` (or meets metal contact or a
non-finite value) is rejected and retried with half the step (the paper's flowchart). Step size:
with `error_tolerance` > 0 (and no journal on its asperities) the local error estimate sets it
below `max_step` (error_ratio, step_factor: a step above the bound is taken again, shorter);
otherwise, the paper's rule: after a step that converged in at most EASY_ITERATIONS iterations the
step grows by `growth` (1.25x in table1) back up to `max_step`.

A step that starts with a journal on its asperities takes Newmark's rule with numerical damping
alpha = `contact_damping` (StepControl.contact_parameters): the contact's and the squeeze film's
modes there lie far above 1/h, the average-acceleration rule keeps them ringing, and the ringing
drives the iterates across the squeeze film's kink at zero velocity (docs/model.md, "Numerical
damping on the asperities"). Elsewhere the rule is `gamma`, `beta` as given.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
import math
from typing import Any, ClassVar

import numpy as np

from .errors import CompressorError, ConvergenceError, InputError, MetalContactError
from .parameters import Parameters, register_check


@dataclass
class NewmarkState:
    """Integrator state: time (s), Newmark DOFs X, V, a, the last solution z and the step size (s)."""

    t: float
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    z: np.ndarray
    h: float
    steps: int = 0
    rejected: int = 0
    iterations: int = 0

    def copy(self) -> NewmarkState:
        return NewmarkState(self.t, self.x.copy(), self.v.copy(), self.a.copy(), self.z.copy(),
                            self.h, self.steps, self.rejected, self.iterations)

    def to_dict(self) -> dict[str, Any]:
        return {"t": self.t, "x": self.x.tolist(), "v": self.v.tolist(), "a": self.a.tolist(),
                "z": self.z.tolist(), "h": self.h, "steps": self.steps, "rejected": self.rejected,
                "iterations": self.iterations}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> NewmarkState:
        """The state of `to_dict` (keys it does not name are ignored)."""
        return cls(float(d["t"]), np.array(d["x"], float), np.array(d["v"], float),
                   np.array(d["a"], float), np.array(d["z"], float), float(d["h"]),
                   int(d["steps"]), int(d["rejected"]), int(d["iterations"]))


@dataclass
class StepControl:
    """Newmark parameters and step limits (s); tolerance on scaled iterate changes (1);
    error_tolerance, the bound on a step's scaled local error (1; 0: the cap rule alone);
    contact_damping, Newmark's numerical damping alpha on the asperities (1; 0: none). Its
    constants (upper case) are the algorithm's, the same for every parameter set."""

    gamma: float = 0.5
    beta: float = 0.25
    initial_step: float = 2e-5
    min_step: float = 1e-8
    max_step: float = 5e-5
    tolerance: float = 1e-6
    max_iterations: int = 8
    predictor: str = "taylor"
    growth: float = 1.25
    error_tolerance: float = 0.0
    contact_damping: float = 0.0

    # a step that converged in at most this many corrector iterations was easy: the step may grow
    # (chord Newton converges in 2-3 on these films, measured)
    EASY_ITERATIONS: ClassVar[int] = 3
    # the corrector's bound on the change of X is tolerance h / max_step down to steps of this fraction
    # of max_step, and tolerance times this fraction below: there the half-Sommerfeld film's kink at
    # zero squeeze velocity (a journal whirling at half the shaft speed, or at rest) leaves an iterate
    # cycle that shorter steps do not shrink (measured: 2.9e-9 x scale at 18 ns in a coast-down)
    SHORT_STEP_FLOOR: ClassVar[float] = 0.1
    # on the asperities, an iterate whose change is above this fraction of the previous one's is not
    # contracting: the corrector takes the tangent at that iterate. The contact stiffness grows
    # exponentially as the film thins, the friction torque follows it, and the squeeze film of a
    # journal at rest has a kink at zero velocity (its positive half turns with the velocity): the
    # predictor's tangent goes stale there (measured, the stall set's first 2 ms: 3337 steps with a
    # fixed tangent, 221 with this). Off the asperities the tangent stays the predictor's.
    REFRESH_RATIO: ClassVar[float] = 0.5
    # error-controlled steps: the next step is SAFETY (1 / error ratio)^(1/3) times this one (the
    # estimate is third order in h), at least SHRINK_LIMIT times it. SAFETY is below the usual 0.9: on
    # the default experiment 0.9 rejects 19 % of the steps on the error, 0.75 rejects 3 % and takes 12 %
    # more steps, fewer in all (measured over 0.2 s, short bearing, error_tolerance 1e-4 .. 3e-4)
    SAFETY: ClassVar[float] = 0.75
    SHRINK_LIMIT: ClassVar[float] = 0.2
    # the factor is rounded down to a power of 2^(1/FACTOR_LEVELS): steps from a discrete ladder, so that
    # the last-bit differences of two engines (or two platforms' libm) do not pass into the step size
    # and from there into every later step (a continuous factor left the engines 3e-8 apart in
    # p_max after 0.03 s; with the ladder they take the same steps as with the cap alone)
    FACTOR_LEVELS: ClassVar[int] = 4

    @classmethod
    def from_parameters(cls, params: Parameters) -> StepControl:
        """The step control of a parameter set; its first step is at most the cap (max_step)."""
        g = params.integrator
        return cls(g.newmark_gamma, g.newmark_beta, min(g.initial_step, g.max_step), g.min_step, g.max_step,
                   g.tolerance, g.max_iterations, g.predictor, g.step_growth, g.error_tolerance,
                   g.contact_damping)

    def contact_parameters(self) -> tuple[float, float]:
        """(gamma, beta) of a step that starts with a journal on its asperities: Newmark's rule
        with numerical damping alpha = contact_damping, gamma = 1/2 + alpha, beta = (1 + alpha)^2 / 4
        (Hughes, The Finite Element Method, 9.1), or the rule's own where that damps more."""
        gamma = max(self.gamma, 0.5 + self.contact_damping)
        return gamma, max(self.beta, 0.25 * (gamma + 0.5) ** 2)

    @property
    def contact_gamma(self) -> float:
        return self.contact_parameters()[0]

    @property
    def contact_beta(self) -> float:
        return self.contact_parameters()[1]

    @property
    def heun(self) -> int:
        """1 for the paper's Heun predictor, 0 for the Taylor one."""
        return int(self.predictor == "heun")


@register_check
def _parameter_problems(v: Mapping[str, Any]) -> list[str]:
    """The integrator's settings: an unconditionally stable rule, a step that can grow, ordered step limits."""
    problems = []
    gamma, beta = v["integrator.newmark_gamma"], v["integrator.newmark_beta"]
    # unconditional stability needs 2 beta >= gamma >= 1/2; the rule kept here is the stricter
    # beta >= (gamma + 1/2)^2 / 4, which also damps the highest frequencies most for a given gamma
    # (Hughes, The Finite Element Method, 9.1): spurious film-mode oscillation is what it prevents
    if gamma < 0.5 or beta < 0.25 * (gamma + 0.5) ** 2:
        problems.append("integrator: Newmark here needs gamma >= 1/2 and beta >= (gamma + 1/2)^2 / 4: "
                        "unconditionally stable with the most high-frequency damping "
                        f"(got gamma={gamma}, beta={beta})")
    if v["integrator.step_growth"] < 1.0:
        problems.append(f"integrator.step_growth must be >= 1, got {v['integrator.step_growth']}")
    # the first step is min(initial_step, max_step): a cap set below initial_step shortens it
    if not v["integrator.min_step"] <= min(v["integrator.initial_step"], v["integrator.max_step"]):
        problems.append(f"integrator.min_step: {v['integrator.min_step']:g} s is above the first step "
                        f"min(initial_step, max_step) = {min(v['integrator.initial_step'], v['integrator.max_step']):g} s")
    return problems


class NewmarkIntegrator:
    """Drives a problem with `equations(t, x, v) -> (A, rhs)`, `tangents(t, x, v) -> (Kt, Ct)`,
    `on_asperities(x) -> bool`, `inner_acceleration_change(t) -> float` (the largest scaled
    acceleration change, 1/s^2, of DOFs its equations step within themselves, for the step ending at
    t: they join the error estimate; 0 for none), index arrays `accel_index` (z -> a) and
    `equation_rows` (rows of the X-DOF equations) and the per-DOF iterate scale `scale`."""

    def __init__(self, problem: Any, control: StepControl) -> None:
        self.problem = problem
        self.control = control
        self.last_failure = None
        self._chord_block = np.ix_(problem.equation_rows, problem.accel_index)

    def initial_state(self, t0: float, x0: Sequence[float] | np.ndarray,
                      v0: Sequence[float] | np.ndarray) -> NewmarkState:
        """State at t0 with consistent initial accelerations from the system (paper: M^-1 Q at t0)."""
        z = self._solve(t0, x0, v0)
        return NewmarkState(t0, np.array(x0, float), np.array(v0, float),
                            z[self.problem.accel_index].copy(), z, self.control.initial_step)

    @staticmethod
    def _lu_solve(a, rhs):
        """LU solve (numpy's LAPACK). scipy's dgesv saves 13 us a call (~7 % of a step) but costs an
        import of scipy.linalg in every FMU process (+0.24 s, +28 MiB resident, measured): not taken."""
        z = np.linalg.solve(a, rhs)
        if not np.all(np.isfinite(z)):
            raise FloatingPointError("non-finite solution of the system")
        return z

    def _solve(self, t, x, v):
        return self._lu_solve(*self.problem.equations(t, x, v))

    def try_step(self, s: NewmarkState, h: float) -> NewmarkState | None:
        """One Newmark step of size h from state s; returns the new state or None (not converged)."""
        c = self.control
        p = self.problem
        t1 = s.t + h
        gamma, beta = c.contact_parameters() if p.on_asperities(s.x) else (c.gamma, c.beta)
        xp = s.x + h * s.v + h * h * (0.5 - beta) * s.a
        vp = s.v + h * (1.0 - gamma) * s.a
        try:
            if c.predictor == "heun":
                a_k = self._solve(t1, s.x + h * s.v, s.v + h * s.a)[p.accel_index]
            else:
                a_k = s.a.copy()
            bh2, gh = beta * h * h, gamma * h
            limit = c.tolerance * max(h / c.max_step, c.SHORT_STEP_FLOOR)
            kt, ct = p.tangents(t1, xp + bh2 * a_k, vp + gh * a_k)
            chord = bh2 * kt + gh * ct
            x_k = xp + bh2 * a_k
            change = previous = np.inf
            matrix = None   # the system's matrix with the chord at the step's first iterate
            for it in range(1, c.max_iterations + 1):
                v_k = vp + gh * a_k
                refresh = change > c.REFRESH_RATIO * previous and p.on_asperities(x_k)
                if refresh:
                    kt, ct = p.tangents(t1, x_k, v_k)   # not contracting on the asperities: a new tangent
                    chord = bh2 * kt + gh * ct
                a_mat, rhs = p.equations(t1, x_k, v_k)
                if matrix is None or refresh:
                    a_mat[self._chord_block] += chord
                    rhs[p.equation_rows] += chord @ a_k
                    z = self._lu_solve(a_mat, rhs)
                    matrix = a_mat
                else:   # that matrix corrects the iterate by the system's residual: one LU a step
                    z = z + self._lu_solve(matrix, rhs - a_mat @ z)
                a_new = z[p.accel_index]
                x_new = xp + bh2 * a_new
                previous, change = change, np.max(np.abs(x_new - x_k) / p.scale)
                a_k, x_k = a_new, x_new
                if change <= limit:
                    return NewmarkState(t1, x_k, vp + gh * a_k, a_k, z, s.h, s.steps + 1,
                                        s.rejected, it)
            self.last_failure = f"corrector did not converge in {c.max_iterations} iterations " \
                                f"(last change {change:.3g} x scale) at t = {t1:.6g} s, h = {h:.3g} s"
        except (MetalContactError, InputError) as exc:   # kept whole: a domain's error (a gas state outside its table)
            self.last_failure = exc
        except (FloatingPointError, ValueError, np.linalg.LinAlgError) as exc:
            self.last_failure = f"{exc} at t = {t1:.6g} s, h = {h:.3g} s"
        return None

    def error_ratio(self, s: NewmarkState, new: NewmarkState, h: float) -> float:
        """The step's local error over its bound: the Zienkiewicz-Xie estimate of Newmark's
        displacement error, |beta - 1/6| h^2 |a_{n+1} - a_n| (third order in h), per DOF over
        error_tolerance x scale, the largest; the DOFs the problem steps within its equations (the
        reeds, `inner_acceleration_change`) with theirs."""
        c = self.control
        largest = max(float(np.max(np.abs(new.a - s.a) / self.problem.scale)),
                      self.problem.inner_acceleration_change(new.t))
        return abs(c.beta - 1.0 / 6.0) * h * h * largest / c.error_tolerance

    def step_factor(self, ratio: float) -> float:
        """The factor on h for a local error `ratio` (error_ratio): SAFETY ratio^(-1/3) between
        SHRINK_LIMIT and the step growth, rounded down to a power of 2^(1/FACTOR_LEVELS)."""
        c = self.control
        f = c.growth if ratio <= 0.0 else min(c.growth, max(c.SHRINK_LIMIT, c.SAFETY * ratio ** (-1.0 / 3.0)))
        return 2.0 ** (math.floor(c.FACTOR_LEVELS * math.log2(f)) / c.FACTOR_LEVELS)

    def advance(self, s: NewmarkState, t_end: float,
                on_step: Callable[[NewmarkState], None] | None = None) -> NewmarkState:
        """Integrate from state s to t_end (s) with step rejection and growth; returns the new state.

        on_step(state) is called after every accepted step. Raises MetalContactError or
        ConvergenceError when no step >= min_step converges.
        """
        c = self.control
        state = s
        while state.t < t_end - 1e-15 * max(1.0, abs(t_end)):
            h = min(state.h, t_end - state.t)
            new = self.try_step(state, h)
            if new is None:
                state = state.copy()
                state.h = 0.5 * h
                state.rejected += 1
                if state.h < c.min_step:
                    if isinstance(self.last_failure, CompressorError):
                        raise self.last_failure
                    raise ConvergenceError(f"step rejected down to {state.h:.3g} s < min_step "
                                           f"{c.min_step:.3g} s: {self.last_failure}")
                continue
            full = h >= state.h * 0.999   # not cut short by t_end
            if c.error_tolerance > 0.0 and not self.problem.on_asperities(new.x):
                ratio = self.error_ratio(state, new, h)
                factor = self.step_factor(ratio)
                if ratio > 1.0 and h * factor >= c.min_step:   # the error bound missed: a shorter step
                    state = state.copy()
                    state.h = h * factor
                    state.rejected += 1
                    continue
                if full and (factor < 1.0 or new.iterations <= c.EASY_ITERATIONS):
                    new.h = min(h * factor, c.max_step)
            elif new.iterations <= c.EASY_ITERATIONS and full:
                new.h = min(state.h * c.growth, c.max_step)
            state = new
            if on_step is not None:
                on_step(state)
        return state
