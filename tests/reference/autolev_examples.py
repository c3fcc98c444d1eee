"""Reference accelerations for the four AUTOLEV examples in
tests/fixtures/autolev/, from SymPy's KanesMethod.

Each model is built as SymPy's own AUTOLEV parser translates it (the .py
files beside the .al files in SymPy's test suite,
sympy/parsing/autolev/test-examples/pydy-example-repo/), then M u' = f is
solved at a few random states and parameter values. Names are the .kane
names `kane import` gives (AUTOLEV's spelling; a coordinate Q with no
speed of its own in AUTOLEV gets the speed Q_rate).

    python3 tests/reference/autolev_examples.py

writes tests/fixtures/autolev/reference.json; tests/autolev_import.rs
reads it. SymPy 1.14.
"""

import json
import random
from pathlib import Path

import sympy as sm
import sympy.physics.mechanics as me

t = me.dynamicsymbols._t


def solve(kane, subs):
    m = kane.mass_matrix.subs(subs).evalf()
    f = kane.forcing.subs(subs).evalf()
    return list(m.LUsolve(f))


def chaos_pendulum(rng):
    g, lb, w, h, ma, mb = sm.symbols("G LB W H MA MB")
    theta, phi, omega, alpha = me.dynamicsymbols("THETA PHI OMEGA ALPHA")
    n = me.ReferenceFrame("N")
    a = n.orientnew("A", "Axis", [theta, n.y])
    b = a.orientnew("B", "Axis", [phi, a.z])
    a.set_ang_vel(n, omega * n.y)
    b.set_ang_vel(a, alpha * a.z)
    o = me.Point("O")
    o.set_vel(n, 0)
    la = (lb - h / 2) / 2
    ao = o.locatenew("AO", la * a.z)
    bo = o.locatenew("BO", lb * a.z)
    ao.v2pt_theory(o, n, a)
    bo.v2pt_theory(o, n, a)
    iaxx = sm.Rational(1, 12) * ma * (2 * la) ** 2
    body_a = me.RigidBody("A", ao, a, ma, (me.inertia(a, iaxx, iaxx, 0), ao))
    body_b = me.RigidBody(
        "B",
        bo,
        b,
        mb,
        (
            me.inertia(
                b,
                sm.Rational(1, 12) * mb * h**2,
                sm.Rational(1, 12) * mb * (w**2 + h**2),
                sm.Rational(1, 12) * mb * w**2,
            ),
            bo,
        ),
    )
    kd = [theta.diff(t) - omega, phi.diff(t) - alpha]
    loads = [(ao, ma * g * n.z), (bo, mb * g * n.z)]
    kane = me.KanesMethod(n, q_ind=[theta, phi], u_ind=[omega, alpha], kd_eqs=kd)
    kane.kanes_equations([body_a, body_b], loads)
    cases = []
    for _ in range(3):
        v = {
            "G": rng.uniform(5, 15),
            "LB": rng.uniform(0.1, 0.5),
            "W": rng.uniform(0.1, 0.4),
            "H": rng.uniform(0.05, 0.2),
            "MA": rng.uniform(0.01, 1),
            "MB": rng.uniform(0.05, 1),
            "THETA": rng.uniform(-3, 3),
            "PHI": rng.uniform(-3, 3),
            "OMEGA": rng.uniform(-2, 2),
            "ALPHA": rng.uniform(-2, 2),
        }
        subs = {g: v["G"], lb: v["LB"], w: v["W"], h: v["H"], ma: v["MA"], mb: v["MB"]}
        subs.update({theta: v["THETA"], phi: v["PHI"], omega: v["OMEGA"], alpha: v["ALPHA"]})
        ud = solve(kane, subs)
        cases.append({"values": v, "udot": {"OMEGA": float(ud[0]), "ALPHA": float(ud[1])}})
    return cases


def double_pendulum(rng):
    l, m, g = sm.symbols("L M G")
    q1, q2, u1, u2 = me.dynamicsymbols("Q1 Q2 U1 U2")
    n = me.ReferenceFrame("N")
    a = n.orientnew("A", "Axis", [q1, n.z])
    b = n.orientnew("B", "Axis", [q2, n.z])
    a.set_ang_vel(n, u1 * n.z)
    b.set_ang_vel(n, u2 * n.z)
    o = me.Point("O")
    o.set_vel(n, 0)
    p = o.locatenew("P", l * a.x)
    r = p.locatenew("R", l * b.x)
    p.v2pt_theory(o, n, a)
    r.v2pt_theory(p, n, b)
    pp, rr = me.Particle("P", p, m), me.Particle("R", r, m)
    kd = [q1.diff(t) - u1, q2.diff(t) - u2]
    kane = me.KanesMethod(n, q_ind=[q1, q2], u_ind=[u1, u2], kd_eqs=kd)
    kane.kanes_equations([pp, rr], [(p, m * g * n.x), (r, m * g * n.x)])
    cases = []
    for _ in range(3):
        v = {
            "L": rng.uniform(0.5, 2),
            "M": rng.uniform(0.5, 2),
            "G": rng.uniform(5, 15),
            "Q1": rng.uniform(-3, 3),
            "Q2": rng.uniform(-3, 3),
            "U1": rng.uniform(-2, 2),
            "U2": rng.uniform(-2, 2),
        }
        subs = {l: v["L"], m: v["M"], g: v["G"], q1: v["Q1"], q2: v["Q2"], u1: v["U1"], u2: v["U2"]}
        ud = solve(kane, subs)
        cases.append({"values": v, "udot": {"U1": float(ud[0]), "U2": float(ud[1])}})
    return cases


def mass_spring_damper(rng):
    m, k, b, g = sm.symbols("M K B G")
    position, speed = me.dynamicsymbols("POSITION SPEED")
    o = me.dynamicsymbols("O")
    ceiling = me.ReferenceFrame("CEILING")
    origin = me.Point("ORIGIN")
    origin.set_vel(ceiling, 0)
    block = origin.locatenew("BLOCK", position * ceiling.x)
    block.set_vel(ceiling, speed * ceiling.x)
    magnitude = m * g - k * position - b * speed + o * sm.sin(t)
    kane = me.KanesMethod(
        ceiling, q_ind=[position], u_ind=[speed], kd_eqs=[position.diff(t) - speed]
    )
    kane.kanes_equations([me.Particle("BLOCK", block, m)], [(block, magnitude * ceiling.x)])
    cases = []
    for _ in range(3):
        v = {
            "M": rng.uniform(0.5, 2),
            "K": rng.uniform(0.5, 5),
            "B": rng.uniform(0, 1),
            "G": rng.uniform(5, 15),
            "O": rng.uniform(-3, 3),
            "t": rng.uniform(0, 10),
            "POSITION": rng.uniform(-1, 1),
            "SPEED": rng.uniform(-2, 2),
        }
        subs = {o: v["O"]}
        subs.update({m: v["M"], k: v["K"], b: v["B"], g: v["G"]})
        subs.update({position: v["POSITION"], speed: v["SPEED"]})
        subs[t] = v["t"]
        ud = solve(kane, subs)
        cases.append({"values": v, "udot": {"SPEED": float(ud[0])}})
    return cases


def non_min_pendulum(rng):
    l, m, g = sm.symbols("L M G")
    q1, q2 = me.dynamicsymbols("Q1 Q2")
    u1, u2 = me.dynamicsymbols("Q1_rate Q2_rate")
    n = me.ReferenceFrame("N")
    pn = me.Point("PN")
    pn.set_vel(n, 0)
    a = n.orientnew("A", "Axis", [sm.atan(q2 / q1), n.z])
    p = pn.locatenew("P", q1 * n.x + q2 * n.y)
    # As in the AUTOLEV file: V_P_N> = DT(P_P_PN>, N), the rate of the
    # position of PN from P (the negative of P's velocity).
    p.set_vel(n, pn.pos_from(p).dt(n))
    f_v = me.dot(p.vel(n).express(a), a.x)
    kd = [q1.diff(t) - u1, q2.diff(t) - u2]
    kane = me.KanesMethod(
        n,
        q_ind=[q1, q2],
        u_ind=[u2],
        u_dependent=[u1],
        kd_eqs=kd,
        velocity_constraints=[f_v],
    )
    kane.kanes_equations([me.Particle("P", p, m)], [(p, m * g * n.x)])
    # The constraint in the speeds, for a consistent u1.
    f_u = f_v.subs({q1.diff(t): u1, q2.diff(t): u2})
    cases = []
    for _ in range(3):
        v = {"L": rng.uniform(0.5, 2), "M": rng.uniform(0.5, 2), "G": rng.uniform(5, 15)}
        v["Q2"] = rng.uniform(-0.8, 0.8) * v["L"]
        v["Q1"] = (v["L"] ** 2 - v["Q2"] ** 2) ** 0.5
        v["Q2_rate"] = rng.uniform(-2, 2)
        subs = {l: v["L"], m: v["M"], g: v["G"], q1: v["Q1"], q2: v["Q2"], u2: v["Q2_rate"]}
        v["Q1_rate"] = float(sm.solve(f_u.subs(subs), u1)[0])
        subs[u1] = v["Q1_rate"]
        ud = solve(kane, subs)
        # KanesMethod's speeds are the independent ones, then the dependent.
        cases.append({"values": v, "udot": {"Q2_rate": float(ud[0])}})
    return cases


def main():
    rng = random.Random(20261225)
    out = {
        "chaos_pendulum": chaos_pendulum(rng),
        "double_pendulum": double_pendulum(rng),
        "mass_spring_damper": mass_spring_damper(rng),
        "non_min_pendulum": non_min_pendulum(rng),
    }
    path = Path(__file__).resolve().parents[1] / "fixtures" / "autolev" / "reference.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
