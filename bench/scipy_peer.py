"""The peer: the paper's two robots in SciPy, as a competent SciPy user writes them.

Equations: ../shared/spec/models.md (the same as vibrobot's, with the paper's parameters).
`solve_ivp` has no state reset, so each clutch or contact switch ends the call (terminal
events with directions) and the loop restarts it in the new mode. The clutch release depends
on time explicitly, so `max_step` is a quarter excitation period (without it SciPy strides
over releases). Each restart passes the last step size as `first_step`, so SciPy does not
re-run its starting-step heuristic. Right-hand sides use `math` on Python floats, the
fastest way to evaluate a 2- or 4-component system in CPython.

Run `python scipy_peer.py --json OUT.json` for the timings the comparison reads.
"""

import argparse
import json
import math
import statistics
import sys
import time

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


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", required=True, help="output file")
    ap.add_argument("--t-end", type=float, default=3.0)
    ap.add_argument("--reps", type=int, default=5, help="timed repetitions per point (median)")
    ap.add_argument("--rtols", default="1e-3,1e-4,1e-5,1e-6,1e-7,1e-8,1e-9,1e-10,1e-11,1e-12")
    args = ap.parse_args()
    rtols = [float(r) for r in args.rtols.split(",")]
    out = []
    for name, make in CASES.items():
        for ours, scipy_name in METHODS.items():
            for rtol in rtols:
                robot = make()
                atol = rtol * 1e-3
                times = []
                for _ in range(args.reps):
                    t0 = time.perf_counter()
                    y, nfev, events = simulate(robot, args.t_end, scipy_name, rtol, atol)
                    times.append(time.perf_counter() - t0)
                out.append({"case": name, "method": ours, "rtol": rtol, "atol": atol,
                            "time_s": statistics.median(times), "nfev": nfev,
                            "events": events, "x_end": y[0], "t_end": args.t_end})
                print(f"{name:18} {ours:7} rtol {rtol:.0e}: {statistics.median(times) * 1e3:9.2f} ms,"
                      f" {nfev:7} RHS, x = {y[0]:.12f}", file=sys.stderr)
    with open(args.json, "w") as fh:
        json.dump({"scipy": __import__("scipy").__version__, "python": sys.version.split()[0],
                   "results": out}, fh, indent=1)


if __name__ == "__main__":
    main()
