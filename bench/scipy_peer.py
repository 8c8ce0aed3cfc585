"""The peer: the paper's two robots in SciPy, as a competent SciPy user writes them.

Equations: the user guide's docs/src/models/paper-robots.md (the same as vibrobot's, with the
paper's parameters).
`solve_ivp` has no state reset, so each clutch or contact switch ends the call (terminal
events with directions) and the loop restarts it in the new mode. The clutch release depends
on time explicitly, so `max_step` is a quarter excitation period (without it SciPy strides
over releases). Each restart passes the last step size as `first_step`, so SciPy does not
re-run its starting-step heuristic. Right-hand sides use `math` on Python floats, the
fastest way to evaluate a 2- or 4-component system in CPython.

The comparison (`crates/vibrobot-cli/examples/versus_scipy.rs`, started by `compare.sh`)
runs this file as a server, so that it can interleave SciPy's repetitions with vibrobot's and
both programs see the same machine load. Protocol, one JSON object per line: on start the peer
writes `{"scipy", "python", "cases", "methods"}`; then for each request
`{"case", "method", "rtol", "atol", "t_end", "reps"}` on stdin it runs the case `reps` times and
writes `{"times": [s, ...], "nfev", "events", "x_end"}`, or `{"error": "..."}` for a bad request.
It stops at the end of its input.
"""

import json
import math
import sys
import time

import scipy
from scipy.integrate import solve_ivp

M1, M2, R, DELTA0, K1, K2 = 1.05, 0.1, 0.028, 0.009, 22.0, 1000.0


class Centrifugal:
    """Eqs (5)-(7): (m1 + m2) a1 = m2 r w^2 cos(wt) while rolling, a1 = 0 while stuck."""

    def __init__(self, f):
        self.w = 2.0 * math.pi * f
        self.mass = M1 + M2
        self.f0 = M2 * R * self.w * self.w
        self.period = 1.0 / f
        self.dim = 2

    def initial(self):
        return [0.0, 0.0], ("roll",)

    def force(self, t, y, mode):
        return self.f0 * math.cos(self.w * t)

    def system(self, mode):
        w, f0, mass = self.w, self.f0, self.mass
        if mode[0] == "roll":
            def rhs(t, y):
                return [y[1], f0 * math.cos(w * t) / mass]

            def lock(t, y):
                return y[1]

            lock.terminal, lock.direction = True, -1
            return rhs, [lock]

        def rhs_stuck(t, y):
            return [0.0, 0.0]

        def release(t, y):
            return f0 * math.cos(w * t)

        release.terminal, release.direction = True, 1
        return rhs_stuck, [release]

    def switch(self, mode, which, t, y):
        if mode[0] == "roll":
            if self.force(t, y, mode) < 0.0:
                y[1] = 0.0
                return ("stuck",)
            return mode  # a graze: keeps rolling
        return ("roll",)


class Solenoid:
    """Eqs (1)-(4), paper inertia M_b = m1 + m2, harmonic force F0 cos(wt)."""

    def __init__(self, f, amplitude=3.979):
        self.w = 2.0 * math.pi * f
        self.f0 = amplitude
        self.mb = M1 + M2
        self.period = 1.0 / f
        self.dim = 4

    def initial(self):
        return [0.0, 0.0, 0.0, 0.0], ("roll", "open")

    def force(self, t, y, mode):
        d = y[2] - y[0]
        contact = K2 * (d - DELTA0) if mode[1] == "closed" else 0.0
        return self.f0 * math.cos(self.w * t) + K1 * d + contact

    def system(self, mode):
        w, f0, mb = self.w, self.f0, self.mb
        closed = mode[1] == "closed"
        rolling = mode[0] == "roll"

        def rhs(t, y):
            d = y[2] - y[0]
            spring = K1 * d + (K2 * (d - DELTA0) if closed else 0.0)
            f = f0 * math.cos(w * t)
            a1 = (f + spring) / mb if rolling else 0.0
            return [y[1], a1, y[3], (-f - spring) / M2]

        if rolling:
            def clutch(t, y):
                return y[1]

            clutch.direction = -1
        else:
            def clutch(t, y):
                d = y[2] - y[0]
                return f0 * math.cos(w * t) + K1 * d + (K2 * (d - DELTA0) if closed else 0.0)

            clutch.direction = 1

        def gap(t, y):
            return y[2] - y[0] - DELTA0

        gap.direction = -1 if closed else 1
        clutch.terminal = gap.terminal = True
        return rhs, [clutch, gap]

    def switch(self, mode, which, t, y):
        clutch, contact = mode
        if which == 0:
            if clutch == "roll":
                if self.force(t, y, mode) < 0.0:
                    y[1] = 0.0
                    clutch = "stuck"
            else:
                clutch = "roll"
        else:
            contact = "open" if contact == "closed" else "closed"
        return (clutch, contact)


def simulate(robot, t_end, method, rtol, atol):
    """The restart loop; returns (final state, RHS evaluations, events)."""
    y, mode = robot.initial()
    t, nfev, events = 0.0, 0, 0
    h = None
    max_step = 0.25 * robot.period
    while t < t_end:
        rhs, evs = robot.system(mode)
        first = None if h is None else min(h, t_end - t)
        sol = solve_ivp(rhs, (t, t_end), y, method=method, rtol=rtol, atol=atol,
                        events=evs, max_step=max_step, first_step=first)
        nfev += sol.nfev
        if len(sol.t) > 1 and sol.t[-1] > sol.t[-2]:
            h = min(max_step, sol.t[-1] - sol.t[-2])
        if sol.status == 1:
            which = next(i for i, te in enumerate(sol.t_events) if len(te))
            t_event = float(sol.t_events[which][0])
            y = [float(v) for v in sol.y_events[which][0]]
            if t_event <= t:  # the same surface again at the restart point: step past it
                t_event = math.nextafter(t, math.inf)
            mode = robot.switch(mode, which, t_event, y)
            t = t_event
            events += 1
        elif sol.status == 0:
            t, y = t_end, [float(v) for v in sol.y[:, -1]]
        else:
            raise RuntimeError(sol.message)
    return y, nfev, events


CASES = {
    "centrifugal 6 Hz": lambda: Centrifugal(6.0),
    "centrifugal 9 Hz": lambda: Centrifugal(9.0),
    "solenoid 6 Hz": lambda: Solenoid(6.0),
}
METHODS = {"dopri5": "RK45", "dop853": "DOP853"}


def answer(req):
    """Runs one request: `reps` timed repetitions of one case, method and tolerance."""
    if req.get("case") not in CASES:
        return {"error": f"case = {req.get('case')!r} is not one of {sorted(CASES)}"}
    if req.get("method") not in METHODS:
        return {"error": f"method = {req.get('method')!r} is not one of {sorted(METHODS)}"}
    reps = req.get("reps")
    if not isinstance(reps, int) or reps < 1:
        return {"error": f"reps = {reps!r} must be an integer >= 1"}
    robot = CASES[req["case"]]()
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        y, nfev, events = simulate(robot, req["t_end"], METHODS[req["method"]], req["rtol"], req["atol"])
        times.append(time.perf_counter() - t0)
    return {"times": times, "nfev": nfev, "events": events, "x_end": y[0]}


def main():
    print(json.dumps({"scipy": scipy.__version__, "python": sys.version.split()[0],
                      "cases": list(CASES), "methods": list(METHODS)}), flush=True)
    for line in sys.stdin:
        print(json.dumps(answer(json.loads(line))), flush=True)


if __name__ == "__main__":
    main()
